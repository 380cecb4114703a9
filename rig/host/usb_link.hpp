#pragma once
// The rig over USB bulk endpoints through libusb-1.0: frames go out on the OUT endpoint as written
// and come back from the IN endpoint in packets of up to 64 bytes; each packet is stamped on the host
// clock when its transfer completes.
//
//   rig: {driver: usb, vid: 0x1209, pid: 0x7453, interface: 0, ep_out: 0x01, ep_in: 0x81}

#include <cstdint>
#include <memory>
#include <string>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "rig/host/link.hpp"

struct libusb_context;
struct libusb_device_handle;

namespace timerig::rig::host {

struct UsbLinkOptions {
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  int interface = 0;
  std::uint8_t ep_out = 0x01;
  std::uint8_t ep_in = 0x81;
};

class UsbLink final : public Link {
 public:
  static constexpr std::size_t kPacketSize = 64;

  /// Opens and claims the device. Throws DeviceError when it cannot.
  UsbLink(const UsbLinkOptions& options, const HostClock& clock);
  ~UsbLink() override;

  [[nodiscard]] std::string name() const override;

 protected:
  void do_write(std::span<const std::uint8_t> bytes) override;
  void do_poll(Duration max_wait) override;
  void do_close() override;

 private:
  UsbLinkOptions options_;
  const HostClock& clock_;
  libusb_context* context_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
};


}  // namespace timerig::rig::host
