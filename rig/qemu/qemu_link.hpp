#pragma once
// The rig link of a bench's `rig: {driver: qemu, firmware: PATH}`: the firmware running in QEMU
// (QemuMachine) behind its serial socket. The link owns the machine, so QEMU lives exactly as long
// as the session's rig and is stopped however the session ends. It also offers edge injection on
// the rig's inputs, which procedures and tests find through `dynamic_cast<EdgeInjector*>`.

#include <memory>
#include <string>

#include "core/config/config_node.hpp"
#include "rig/host/link.hpp"
#include "rig/qemu/qemu_machine.hpp"

namespace timerig::rig::host {

/// Drives the rig's input pins, for rigs that can be driven from the host (QEMU).
class EdgeInjector {
 public:
  virtual ~EdgeInjector() = default;
  /// Sets input `channel` (0 = PPS in, 1 = photodiode in) to `level`; the rig sees the edge.
  virtual void set_input(std::uint8_t channel, bool level) = 0;
};

class QemuLink final : public Link, public EdgeInjector {
 public:
  QemuLink(QemuOptions options, const HostClock& clock);
  ~QemuLink() override;

  [[nodiscard]] std::string name() const override { return "qemu:" + machine_->firmware(); }
  void set_input(std::uint8_t channel, bool level) override;
  [[nodiscard]] QemuMachine& machine() { return *machine_; }

 protected:
  void do_write(std::span<const std::uint8_t> bytes) override;
  void do_poll(Duration max_wait) override;
  void do_close() override;

 private:
  std::unique_ptr<QemuMachine> machine_;
  std::unique_ptr<StreamSocketLink> serial_;
};

/// The firmware image a bench names: as given, else relative to the bench file, else relative to
/// the build tree this binary came from (where the cross-build puts the images). BadInput naming
/// the bench key when none exists.
std::string resolve_firmware_path(const config::ConfigNode& section, const std::string& path);

}  // namespace timerig::rig::host
