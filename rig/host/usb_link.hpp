#pragma once
// The rig over USB bulk endpoints through libusb-1.0: frames go out on the OUT endpoint as written
// and come back from the IN endpoint in packets of up to 64 bytes.
//
// IN transfers are asynchronous and always pending (several, resubmitted from their completion
// callback), and libusb's events are handled on a thread of the link's own: each packet is stamped
// on the host clock in its completion callback, the moment libusb reaps it, whether or not the
// runtime is pumping the link just then. poll() hands the stamped packets to the receiver on the
// caller's thread.
//
//   rig: {driver: usb, vid: 0x1209, pid: 0x7453, interface: 0, ep_out: 0x01, ep_in: 0x81}

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "rig/host/link.hpp"

struct libusb_context;
struct libusb_device_handle;
struct libusb_transfer;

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
  /// IN transfers kept pending: while one completion is being handled, others still receive.
  static constexpr std::size_t kPendingIn = 4;

  /// Opens and claims the device and starts receiving. Throws DeviceError when it cannot. The
  /// clock is read from the link's event thread.
  UsbLink(const UsbLinkOptions& options, const HostClock& clock);
  ~UsbLink() override;

  [[nodiscard]] std::string name() const override;

 protected:
  void do_write(std::span<const std::uint8_t> bytes) override;
  void do_poll(Duration max_wait) override;
  void do_close() override;

 private:
  struct Packet {
    HostTime arrival;
    std::array<std::uint8_t, kPacketSize> bytes{};
    std::size_t size = 0;
  };

  static void on_in_complete(libusb_transfer* transfer);
  void in_completed(libusb_transfer* transfer);
  void fail(const std::string& why);
  void handle_events();
  void release();

  UsbLinkOptions options_;
  const HostClock& clock_;
  libusb_context* context_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
  std::vector<libusb_transfer*> in_transfers_;
  std::vector<std::array<std::uint8_t, kPacketSize>> in_buffers_;
  int in_flight_ = 0;  // touched only by the event thread once it runs
  std::atomic<bool> stopping_{false};
  std::thread events_;

  std::mutex mutex_;  // guards what the event thread hands over
  std::condition_variable arrived_;
  std::deque<Packet> packets_;
  std::string failure_;
};

}  // namespace timerig::rig::host
