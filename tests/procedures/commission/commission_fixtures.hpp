#pragma once
// Airframes for the commissioning tests: random ones within the ranges the procedure must handle,
// and the ground truth each motor was given.

#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/config/airframe.hpp"
#include "core/sim/rng.hpp"
#include "drivers/can/mock/mock_airframe_bus.hpp"
#include "procedures/commission/commission.hpp"
#include "session/session.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/scratch_dir.hpp"

namespace timerig::test {

struct MotorTruth {
  std::string serial;
  double tau_up_ms = 0;
  double tau_down_ms = 0;
  double dead_time_ms = 0;
  std::string extra;  ///< more mock keys (faults)
};

inline std::string motor_yaml(int i, const MotorTruth& m, double hz, int hold, double delay_ms, double noise) {
  return fmt::format(
      "  - {{position: m{}, esc_node_id: {}, serial: {}, blades: {}, mock: {{tau_up_ms: {}, tau_down_ms: {}, "
      "dead_time_ms: {}, rpm_max: 28000, telemetry_hz: {}, telemetry_hold: {}, telemetry_delay_ms: {}, noise_rpm: "
      "{}{}}}}}\n",
      i, 10 + i, m.serial, 2 + i % 2, m.tau_up_ms, m.tau_down_ms, m.dead_time_ms, hz, hold, delay_ms, noise, m.extra);
}

inline std::string airframe_header(const std::string& name, bool tacho, double hold_ms = 1200) {
  return fmt::format(
      "airframe: {}\nmodel: test-quad\nlimits: {{throttle_min: 0.05, throttle_max: 0.6, max_current_a: 40, "
      "telemetry_timeout_ms: 100}}\n{}steps: {{operating_points: [0.2, 0.35], step: 0.1, repeats: 2, hold_ms: {}, "
      "settle_ms: 1500}}\nmotors:\n",
      name, tacho ? "tacho: {first_channel: 4}\n" : "", hold_ms);
}

/// 4..8 motors, tau 10..150 ms, dead time 0..20 ms, telemetry 50..500 Hz held 1..4 samples.
inline config::Airframe random_airframe(std::uint64_t seed, std::vector<MotorTruth>& truth) {
  auto rng = sim::Rng::stream(seed, "test.airframe");
  const int n = 4 + static_cast<int>(rng.uniform(0, 5));
  std::string yaml = airframe_header(fmt::format("rand-{}", seed), true);
  truth.clear();
  for (int i = 0; i < n; ++i) {
    MotorTruth m{fmt::format("R{}-{}", seed, i), rng.uniform(10, 150), rng.uniform(10, 150), rng.uniform(0, 20), ""};
    yaml += motor_yaml(i, m, rng.uniform(50, 500), 1 + static_cast<int>(rng.uniform(0, 4)), rng.uniform(0, 8),
                       rng.uniform(10, 60));
    truth.push_back(m);
  }
  return config::Airframe::parse(config::ConfigNode::from_string(yaml, fmt::format("rand-{}.yaml", seed)));
}

/// A session on a simulated bench: by default the demo's (with a rig, whose input capture then
/// stamps the tachometer edges).
inline SessionOptions mock_session(std::uint64_t seed, const std::string& bench = "fixtures/benches/mock.yaml") {
  SessionOptions o;
  o.bench_path = source_path(bench);
  o.seed = seed;
  o.quiet = true;
  o.out_dir = scratch_dir("commission").string();
  return o;
}

/// A CAN-only stand (no rig): tachometer edges come from a simulated capture, faults count from t = 0.
inline SessionOptions mock_can_session(std::uint64_t seed) {
  return mock_session(seed, "fixtures/benches/mock-can.yaml");
}

/// The simulated ESCs on a mock bench's bus (their truth: throttle, target, rpm).
inline const std::vector<std::unique_ptr<can::mock::MockEsc>>& mock_escs(
    const procedures::commission::CommissionHardware& hw) {
  return dynamic_cast<const can::mock::MockAirframeBus&>(*hw.bus).escs();
}

}  // namespace timerig::test
