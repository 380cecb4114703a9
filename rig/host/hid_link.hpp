#pragma once
// The rig over USB HID through hidapi's hidraw backend. Every frame travels in one 64-byte report
// (the protocol guarantees a frame fits), zero-padded: to the COBS decoder the padding is empty
// frames. Arrival stamps are taken on the host clock as soon as hid_read returns a report, so
// they carry the 1 ms polling granularity of a full-speed interrupt endpoint and nothing more.
//
//   rig: {driver: hid, path: /dev/hidraw3}         a node
//   rig: {driver: hid, vid: 0x1209, pid: 0x7452}   the first matching device (optionally `serial:`)

#include <memory>
#include <string>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "rig/host/link.hpp"

struct hid_device_;

namespace timerig::rig::host {

class HidLink final : public Link {
 public:
  static constexpr std::size_t kReportSize = 64;

  /// Opens `path` (a /dev/hidraw node). Throws DeviceError when it cannot.
  HidLink(const std::string& path, const HostClock& clock);
  /// Opens the first device with `vid`:`pid` (and `serial` when not empty).
  HidLink(unsigned short vid, unsigned short pid, const std::string& serial, const HostClock& clock);
  ~HidLink() override;

  [[nodiscard]] std::string name() const override { return "hid:" + where_; }
  [[nodiscard]] std::size_t max_chunk() const override { return kReportSize; }

 protected:
  void do_write(std::span<const std::uint8_t> bytes) override;
  void do_poll(Duration max_wait) override;
  void do_close() override;

 private:
  hid_device_* device_ = nullptr;
  std::string where_;
  const HostClock& clock_;
};

}  // namespace timerig::rig::host
