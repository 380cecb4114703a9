#pragma once
// SocketCAN backend: a raw CAN socket bound to one interface, receive stamps from the kernel
// (SO_TIMESTAMPNS, taken when the driver queued the frame, on CLOCK_REALTIME: each converted with
// the realtime offset read around the read that returned it, so a clock step or leap second moves
// no stamp), receive drops counted from the socket's SO_RXQ_OVFL counter, kernel-side filters, and
// error frames turned into the controller state. A bus-off controller refuses to send until the
// kernel reports it restarted. A full transmit queue (ENOBUFS) is retried until the frame goes or
// the send deadline passes, which is an error: a frame is never dropped in silence.
//
//   can: {driver: socketcan, interface: can0, send_timeout_ms: 10}
//     send_timeout_ms  how long a frame may wait for the transmit queue (default 10: one period of
//                      the 100 Hz RawCommand stream, after which the next command supersedes it)

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "core/config/config_node.hpp"
#include "core/time/clock.hpp"
#include "core/time/realtime_stamps.hpp"
#include "drivers/can/can_bus.hpp"
#include "drivers/can/socketcan/can_socket.hpp"

namespace timerig::can {

struct SocketCanOptions {
  std::string interface = "can0";
  Duration send_timeout = milliseconds(10);
};

/// The keys a `can:` section of driver socketcan takes beside `driver`, for ConfigNode::expect_keys.
inline const std::vector<std::string> kSocketCanKeys = {"interface", "send_timeout_ms"};
/// Reads SocketCanOptions from a `can:` section (file:line:key errors for bad values).
SocketCanOptions parse_socketcan_options(const config::ConfigNode& node);

class SocketCanBus final : public CanBus {
 public:
  /// Opens and binds the kernel socket of `options.interface`. Throws DeviceError when the kernel
  /// has no CAN support, the interface does not exist, or a socket option is refused.
  SocketCanBus(const SocketCanOptions& options, const HostClock& clock);
  /// The same on a given socket (a scripted one in tests), with CLOCK_REALTIME read from `realtime`.
  SocketCanBus(const SocketCanOptions& options, std::unique_ptr<CanSocket> socket, const HostClock& clock,
               std::unique_ptr<RealtimeClock> realtime);
  ~SocketCanBus() override = default;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  void send(const CanFrame& frame) override;
  std::optional<CanFrame> receive() override;
  void set_filters(std::vector<CanFilter> filters) override;
  [[nodiscard]] BusState state() const override { return state_; }
  [[nodiscard]] BusCounters counters() const override { return counters_; }
  [[nodiscard]] std::string name() const override { return "socketcan:" + options_.interface; }

  /// Reads whatever the socket holds, waiting at most `max_wait` for the first frame: the I/O pump
  /// a RealRuntime calls while a procedure waits.
  void pump(Duration max_wait);

 private:
  void enable(int level, int option, const void* value, socklen_t size, const char* what);
  /// Reads one frame; false when none was queued.
  bool read_one(const RealtimeReading& before);
  void handle_error_frame(std::uint32_t id, const std::uint8_t* data);

  SocketCanOptions options_;
  std::unique_ptr<CanSocket> socket_;
  const HostClock& clock_;
  std::unique_ptr<RealtimeClock> realtime_;
  std::deque<CanFrame> rx_;
  BusState state_ = BusState::active;
  BusCounters counters_;
  std::uint32_t kernel_drops_ = 0;  // the socket's SO_RXQ_OVFL counter when last seen
};

}  // namespace timerig::can
