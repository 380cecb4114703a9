#pragma once
// A byte link to the rig board: bytes out, bytes in with the host arrival stamp of each chunk, and
// close/lost detection. Serial (termios), USB HID (hidapi), USB bulk (libusb) and the in-process
// sim link implement it; the protocol client above it cannot tell them apart except by latency.
//
// Arrival stamps are on the canonical host clock the link was constructed with, taken as close to
// the hardware as the backend allows (a serial link corrects for the bytes' time on the wire).
// Real links deliver from poll(), which a RealRuntime pump calls; the sim link delivers from
// events of the simulated world and its poll() does nothing.
//
// The base class owns the bookkeeping (handlers, open/lost state) in public non-virtual methods
// and calls the backend's protected hooks.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "core/time/timestamp.hpp"

namespace timerig::rig::host {

class Link {
 public:
  /// Called with each chunk of received bytes and the host time it arrived.
  using Receiver = std::function<void(HostTime arrival, std::span<const std::uint8_t> bytes)>;
  /// Called once when the link goes away (unplugged, rig reset dropped USB, read error).
  using LostHandler = std::function<void(const std::string& why)>;

  virtual ~Link() = default;
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  /// "sim", "hid:/dev/hidraw3", "usb:1-2", "serial:/dev/ttyACM0".
  [[nodiscard]] virtual std::string name() const = 0;
  /// Largest write the transport carries in one piece (64 for HID reports); 0 for a byte stream.
  [[nodiscard]] virtual std::size_t max_chunk() const { return 0; }
  /// The link's settings that shape its timing, for the record's provenance (a serial port's
  /// latency timer); an empty object for links without any.
  [[nodiscard]] virtual nlohmann::json provenance() const { return nlohmann::json::object(); }

  void on_receive(Receiver receiver) { receiver_ = std::move(receiver); }
  void on_lost(LostHandler handler) { lost_handler_ = std::move(handler); }

  /// Sends bytes. Throws DeviceError(lost) when the link is gone.
  void write(std::span<const std::uint8_t> bytes) {
    if (!open_) {
      throw DeviceError(name() + ": link is " + (lost_ ? "lost: " + lost_reason_ : std::string("closed")), true);
    }
    do_write(bytes);
  }
  /// Delivers what has arrived, waiting up to `max_wait` for something to arrive.
  void poll(Duration max_wait) {
    if (open_) {
      do_poll(max_wait);
    }
  }
  void close() {
    if (open_) {
      open_ = false;
      do_close();
    }
  }
  [[nodiscard]] bool is_open() const { return open_; }
  [[nodiscard]] bool lost() const { return lost_; }
  [[nodiscard]] const std::string& lost_reason() const { return lost_reason_; }

 protected:
  Link() = default;
  virtual void do_write(std::span<const std::uint8_t> bytes) = 0;
  virtual void do_poll(Duration max_wait) = 0;
  virtual void do_close() = 0;

  /// Backends call this for each received chunk.
  void deliver(HostTime arrival, std::span<const std::uint8_t> bytes) {
    if (receiver_ && !bytes.empty()) {
      receiver_(arrival, bytes);
    }
  }
  /// Backends call this when the device disappears; the handler runs once.
  void mark_lost(const std::string& why) {
    if (lost_) {
      return;
    }
    lost_ = true;
    lost_reason_ = why;
    if (open_) {
      open_ = false;
      do_close();
    }
    if (lost_handler_) {
      lost_handler_(why);
    }
  }

 private:
  Receiver receiver_;
  LostHandler lost_handler_;
  bool open_ = true;
  bool lost_ = false;
  std::string lost_reason_;
};

}  // namespace timerig::rig::host
