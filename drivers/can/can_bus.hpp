#pragma once
// The capability "a CAN bus": send frames, take received frames with their host stamps, filter,
// and report the controller's error state. SocketCAN and the simulated bus implement it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/can/can_frame.hpp"

namespace timerig::can {

struct BusCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t dropped = 0;  ///< frames the receive path lost (socket overflow, queue full)
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  /// Queues a frame for transmission. Throws DeviceError (lost) when the controller is bus-off.
  virtual void send(const CanFrame& frame) = 0;
  /// The next received frame that passed the filters, if one has arrived.
  virtual std::optional<CanFrame> receive() = 0;
  /// Replaces the receive filters; an empty list accepts everything.
  virtual void set_filters(std::vector<CanFilter> filters) = 0;
  [[nodiscard]] virtual BusState state() const = 0;
  [[nodiscard]] virtual BusCounters counters() const = 0;
  /// Backend and interface, for provenance ("socketcan:can0", "mock").
  [[nodiscard]] virtual std::string name() const = 0;
};

/// True when no filter is set or one of them accepts the frame.
inline bool passes(const std::vector<CanFilter>& filters, const CanFrame& f) {
  if (filters.empty()) {
    return true;
  }
  for (const auto& flt : filters) {
    if (flt.accepts(f)) {
      return true;
    }
  }
  return false;
}

}  // namespace timerig::can
