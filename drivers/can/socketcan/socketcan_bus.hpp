#pragma once
// SocketCAN backend: a raw CAN socket bound to one interface, receive stamps from the kernel
// (SO_TIMESTAMPNS, taken when the driver queued the frame, on CLOCK_REALTIME and mapped onto the
// host's monotonic clock once at open), kernel-side filters, and error frames turned into the
// controller state. A bus-off controller refuses to send until the kernel reports it restarted.

#include <deque>
#include <string>
#include <vector>

#include "core/time/clock.hpp"
#include "drivers/can/can_bus.hpp"

namespace timerig::can {

class SocketCanBus final : public CanBus {
 public:
  /// Opens and binds `interface` ("can0"). Throws DeviceError when the kernel has no CAN support or
  /// the interface does not exist; the message says which.
  SocketCanBus(std::string interface, const HostClock& clock);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  void send(const CanFrame& frame) override;
  std::optional<CanFrame> receive() override;
  void set_filters(std::vector<CanFilter> filters) override;
  [[nodiscard]] BusState state() const override { return state_; }
  [[nodiscard]] BusCounters counters() const override { return counters_; }
  [[nodiscard]] std::string name() const override { return "socketcan:" + interface_; }

  /// Reads whatever the socket holds, waiting at most `max_wait` for the first frame: the I/O pump
  /// a RealRuntime calls while a procedure waits.
  void pump(Duration max_wait);

 private:
  void read_one();
  void handle_error_frame(std::uint32_t id, const std::uint8_t* data);

  std::string interface_;
  const HostClock& clock_;
  int fd_ = -1;
  std::deque<CanFrame> rx_;
  BusState state_ = BusState::active;
  BusCounters counters_;
  // CLOCK_MONOTONIC - CLOCK_REALTIME at open, to bring kernel stamps into the host domain.
  std::int64_t realtime_to_host_ns_ = 0;
};

/// Whether this kernel can open a CAN socket at all (false with EAFNOSUPPORT), and why not.
bool socketcan_available(std::string* why_not);

}  // namespace timerig::can
