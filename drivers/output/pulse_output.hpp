#pragma once
// A way to put a pulse (an LED flash, a camera trigger) on a wire at a chosen canonical time, and to
// learn when it really fired. The rig implements it (it schedules in rig time through its clock
// model and reports the stamp its timer achieved); a mock drives a wire of the simulated world.

#include <cstdint>
#include <string>
#include <vector>

#include "core/time/timestamp.hpp"

namespace timerig::drivers {

struct FiredPulse {
  std::uint32_t id = 0;
  HostTime fired;           ///< achieved rising edge, in canonical time
  Duration uncertainty{0};  ///< one sigma of `fired` (clock-model uncertainty included)
  Duration width{0};        ///< achieved width
  bool late = false;        ///< requested time was already past when it reached the device
  /// The part of `uncertainty` shared by pulses fired close together (a clock model's error, which
  /// wanders slowly): averaging over many pulses does not reduce it. 0 when every pulse's error is
  /// its own (a jitter), which their scatter shows.
  Duration shared_uncertainty{0};
};

class PulseOutput {
 public:
  virtual ~PulseOutput() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// Requests a pulse whose rising edge is at `at` and that lasts `width`; returns its id.
  virtual std::uint32_t schedule(HostTime at, Duration width) = 0;
  /// Pulses fired since the last call, in firing order.
  virtual std::vector<FiredPulse> take_fired() = 0;
  /// How far ahead a pulse must be requested to be fired on time.
  [[nodiscard]] virtual Duration lead_time() const = 0;
};

}  // namespace timerig::drivers
