#include "drivers/can/mock/mock_motor_params.hpp"

namespace timerig::can::mock {

using config::Range;

MockMotorParams parse_mock_motor(const config::ConfigNode& mock) {
  mock.expect_map("a motor's mock block: {tau_up_ms, tau_down_ms, dead_time_ms, rpm_max, ...}");
  mock.expect_keys({"tau_up_ms", "tau_down_ms", "dead_time_ms", "rpm_max", "rpm_per_throttle", "telemetry_hz",
                    "telemetry_hold", "telemetry_delay_ms", "noise_rpm", "current_at_max_a", "voltage_v",
                    "tacho_jitter_us", "telemetry_loss_at_s", "stuck_at_s"});
  MockMotorParams p;
  p.tau_up = from_milliseconds(mock.number("tau_up_ms", Range::positive()));
  p.tau_down = from_milliseconds(mock.number("tau_down_ms", Range::positive()));
  p.dead_time = from_milliseconds(mock.number_or("dead_time_ms", 0.0, Range::non_negative()));
  p.rpm_max = mock.number("rpm_max", Range::positive());
  p.rpm_per_throttle = mock.number_or("rpm_per_throttle", p.rpm_max, Range::positive());
  p.telemetry_hz = mock.number("telemetry_hz", Range::between(1, 10000));
  p.telemetry_hold = static_cast<int>(mock.integer_or("telemetry_hold", 1, Range::between(1, 100)));
  p.telemetry_delay = from_milliseconds(mock.number_or("telemetry_delay_ms", 0.0, Range::non_negative()));
  p.noise_rpm = mock.number_or("noise_rpm", 0.0, Range::non_negative());
  p.current_at_max_a = mock.number_or("current_at_max_a", p.current_at_max_a, Range::non_negative());
  p.voltage_v = mock.number_or("voltage_v", p.voltage_v, Range::positive());
  p.tacho_jitter = from_microseconds(mock.number_or("tacho_jitter_us", 2.0, Range::non_negative()));
  if (mock.has("telemetry_loss_at_s")) {
    p.telemetry_loss_at = from_seconds(mock.number("telemetry_loss_at_s", Range::non_negative()));
  }
  if (mock.has("stuck_at_s")) {
    p.stuck_at = from_seconds(mock.number("stuck_at_s", Range::non_negative()));
  }
  return p;
}

}  // namespace timerig::can::mock
