#pragma once
// The ground truth of a simulated motor unit and its ESC, read from the motor's `mock:` block of an
// airframe file:
//
//   mock: {tau_up_ms: 32, tau_down_ms: 55, dead_time_ms: 6, rpm_max: 28000, telemetry_hz: 200,
//          telemetry_hold: 3, telemetry_delay_ms: 4, noise_rpm: 40}
//
// Optional keys: rpm_per_throttle (rpm at full throttle before saturation; default rpm_max),
// current_at_max_a (current at rpm_max; it grows with rpm cubed; default 30), voltage_v (16.8),
// tacho_jitter_us (the photodiode edge jitter; default 2), and faults: telemetry_loss_at_s (the ESC
// stops sending esc.Status from then on), stuck_at_s (the ESC ignores commands from then on).

#include <optional>

#include "core/config/config_node.hpp"
#include "core/time/duration.hpp"

namespace timerig::can::mock {

struct MockMotorParams {
  Duration tau_up{};
  Duration tau_down{};
  Duration dead_time{};
  double rpm_max = 0;
  double rpm_per_throttle = 0;
  double telemetry_hz = 0;
  int telemetry_hold = 1;
  Duration telemetry_delay{};
  double noise_rpm = 0;
  double current_at_max_a = 30;
  double voltage_v = 16.8;
  Duration tacho_jitter{};
  std::optional<Duration> telemetry_loss_at;
  std::optional<Duration> stuck_at;
};

/// Reads and checks a `mock:` block (closed keys, ranges), failing with file:line:key.
MockMotorParams parse_mock_motor(const config::ConfigNode& mock);

}  // namespace timerig::can::mock
