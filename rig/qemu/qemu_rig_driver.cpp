// Registers `rig: {driver: qemu, firmware: PATH, qemu: BINARY}` with the rig factory. This file is
// linked as an object (not from a static archive) so that its registration always runs.
//
//   firmware   the QEMU firmware image (build/firmware-stm32f4/timerig_fw_qemu.elf)
//   qemu       the emulator binary (default qemu-system-arm from PATH)

#include "core/config/bench.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/qemu/qemu_link.hpp"

namespace timerig::rig::host {
namespace {

std::unique_ptr<Link> open_qemu_link(const config::DeviceConfig& section, Runtime& runtime) {
  section.node.expect_keys({"driver", "firmware", "qemu", "lead_time_ms"});
  QemuOptions options;
  options.firmware = resolve_firmware_path(section.node, section.node.string("firmware"));
  options.qemu = section.node.string_or("qemu", options.qemu);
  return std::make_unique<QemuLink>(options, runtime.clock());
}

const bool registered = [] {
  register_rig_link_driver("qemu", open_qemu_link);
  return true;
}();

}  // namespace
}  // namespace timerig::rig::host
