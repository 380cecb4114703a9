// Coverage of commissioning's published time constants: random airframes (tau up and down, dead
// time, ESC telemetry rate, hold and delay, noise) on the simulated CAN bus, through the real
// procedure, with the response read by the optical tachometer (captured by a simulated rig
// through its clock sync) or by ESC telemetry alone (the delay declared in the airframe, taken
// from an earlier tachometer commissioning of the same ESC model in the calibration store, or not
// known at all, when the dead time is command -> telemetry).

#include "tests/coverage/case_commission.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "calibration/store.hpp"
#include "core/config/airframe.hpp"
#include "core/sim/rng.hpp"
#include "procedures/commission/commission.hpp"
#include "tests/coverage/sim_rig_truth.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/scratch_dir.hpp"

namespace timerig::coverage {

namespace {

using nlohmann::json;

struct MotorDraw {
  std::string serial;
  double tau_up_ms = 0;
  double tau_down_ms = 0;
  double dead_time_ms = 0;
  double telemetry_hz = 0;
  int telemetry_hold = 1;
  double noise_rpm = 0;
};

struct AirframeDraw {
  std::string esc_model;
  double telemetry_delay_ms = 0;  ///< one ESC model: one delay for every motor
  std::vector<MotorDraw> motors;
  double hold_ms = 0;
};

AirframeDraw draw_airframe(sim::Rng& rng, std::uint64_t seed, int motors) {
  AirframeDraw a;
  a.esc_model = fmt::format("esc-cov-{}", seed);
  a.telemetry_delay_ms = rng.uniform(0, 8);
  // One ESC model: one telemetry rate and hold. Every ESC sends its status (3 frames of 160 us at
  // 1 Mbit/s) all the time: keep the bus below half its capacity, as a real bench must, since a
  // saturated bus queues telemetry by an unknown and growing delay.
  const double max_hz = std::min(500.0, 0.5 / (motors * 3 * 160e-6));
  const double telemetry_hz = std::exp(rng.uniform(std::log(50.0), std::log(max_hz)));
  const int telemetry_hold = 1 + static_cast<int>(rng.uniform(0, 13.999));
  double slowest = 0;
  for (int i = 0; i < motors; ++i) {
    MotorDraw m;
    m.serial = fmt::format("COV{}-{}", seed, i);
    m.tau_up_ms = std::exp(rng.uniform(std::log(12.0), std::log(200.0)));
    m.tau_down_ms = m.tau_up_ms * rng.uniform(0.8, 2.0);
    m.dead_time_ms = rng.uniform(0, 20);
    m.telemetry_hz = telemetry_hz;
    m.telemetry_hold = telemetry_hold;
    m.noise_rpm = rng.uniform(10, 60);
    slowest = std::max({slowest, m.tau_up_ms, m.tau_down_ms});
    a.motors.push_back(m);
  }
  // Long enough for the slowest motor to settle before the next step.
  a.hold_ms = std::max(1000.0, 7.0 * slowest);
  return a;
}

enum class DelayKnown { none, declared, from_store };

/// The airframe file: tachometer photodiodes or not, and each motor's ESC model and (declared)
/// telemetry delay as the operator would write them.
config::Airframe airframe_of(const AirframeDraw& a, const std::string& name, bool tacho, DelayKnown delay,
                             double declared_sigma_ms) {
  std::string yaml = fmt::format(
      "airframe: {}\nmodel: cov-hex\nlimits: {{throttle_min: 0.05, throttle_max: 0.6, max_current_a: 40, "
      "telemetry_timeout_ms: 400}}\n{}steps: {{operating_points: [0.2, 0.35], step: 0.1, repeats: 2, hold_ms: {:.0f}, "
      "settle_ms: {:.0f}}}\nmotors:\n",
      name, tacho ? "tacho: {first_channel: 4}\n" : "", a.hold_ms, a.hold_ms + 500);
  for (std::size_t i = 0; i < a.motors.size(); ++i) {
    const auto& m = a.motors[i];
    std::string declared;
    if (delay == DelayKnown::declared) {
      declared = fmt::format(", telemetry_delay_ms: {:.4f}, telemetry_delay_sigma_ms: {:.4f}", a.telemetry_delay_ms,
                             declared_sigma_ms);
    }
    std::string esc_model;
    if (delay != DelayKnown::none) {
      esc_model = fmt::format(", esc_model: {}", a.esc_model);
    }
    yaml += fmt::format(
        "  - {{position: m{}, esc_node_id: {}, serial: {}, blades: {}{}{}, mock: {{tau_up_ms: {:.3f}, tau_down_ms: "
        "{:.3f}, dead_time_ms: {:.3f}, rpm_max: 28000, telemetry_hz: {:.3f}, telemetry_hold: {}, "
        "telemetry_delay_ms: {:.4f}, noise_rpm: {:.1f}}}}}\n",
        i, 10 + i, m.serial, 2 + i % 2, esc_model, declared, m.tau_up_ms, m.tau_down_ms, m.dead_time_ms, m.telemetry_hz,
        m.telemetry_hold, a.telemetry_delay_ms, m.noise_rpm);
  }
  return config::Airframe::parse(config::ConfigNode::from_string(yaml, name + ".yaml"));
}

/// A CAN stand with a simulated rig capturing the photodiodes, on a link of random quality.
std::string rig_bench(std::uint64_t seed) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.commission.rig");
  return write_coverage_bench(
      fmt::format("commission-{}", seed),
      "bench: coverage-commission\n" + lossless_sim_rig_yaml(rng) + "can:\n  driver: mock\n  interface: can0\n");
}

std::string can_bench() { return test::source_path("fixtures/benches/mock-can.yaml"); }

SessionOptions session_options(std::uint64_t seed, const std::string& bench) {
  SessionOptions o;
  o.bench_path = bench;
  o.seed = seed;
  o.quiet = true;
  o.out_dir = test::scratch_dir("coverage-commission").string();
  return o;
}

const json& motor_result(const json& results, const std::string& serial) {
  for (const auto& m : results["motors"]) {
    if (m["serial"] == serial) {
      return m;
    }
  }
  throw std::runtime_error("commission coverage: no result for " + serial);
}

/// The published 95 % interval (a profile interval: not always value +- 1.96 uncertainty).
void add_estimate(Tally& tally, const std::string& name, const json& e, double truth) {
  tally.add_interval(name, e["ci95_low"].get<double>(), e["ci95_high"].get<double>(), truth);
}

/// Runs one commissioning and tallies every motor's constants; `dead_truth_extra_ms` is what the
/// published dead time includes beyond the motor's (the telemetry delay when it is not known).
json run_and_tally(const AirframeDraw& a, const config::Airframe& airframe, std::uint64_t seed,
                   const std::string& bench, Tally& tally, const std::string& prefix, double dead_truth_extra_ms,
                   calibration::Store* store = nullptr) {
  Session session(session_options(seed, bench));
  auto rec = procedures::commission::run(session, airframe, store);
  const json j = rec.to_json();
  if (j["outcome"] != "characterized") {  // commissioning has no limits to judge
    throw std::runtime_error(fmt::format("commission coverage {} seed {}: {} ({})", prefix, seed,
                                         j["outcome"].get<std::string>(), j["results"]["motors"].dump()));
  }
  for (const auto& m : a.motors) {
    const auto& r = motor_result(j["results"], m.serial);
    add_estimate(tally, prefix + " tau_up_ms", r["tau_up_ms"], m.tau_up_ms);
    add_estimate(tally, prefix + " tau_down_ms", r["tau_down_ms"], m.tau_down_ms);
    add_estimate(tally, prefix + " dead_time_ms", r["dead_time_ms"], m.dead_time_ms + dead_truth_extra_ms);
  }
  if (store != nullptr) {
    store->import_record(j);
  }
  return j;
}

constexpr int kMotors = 6;

}  // namespace

void commission_tachometer_case(std::uint64_t seed, Tally& tally) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.commission.tacho");
  const AirframeDraw a = draw_airframe(rng, seed, kMotors);
  run_and_tally(a, airframe_of(a, fmt::format("cov-tacho-{}", seed), true, DelayKnown::none, 0), seed, rig_bench(seed),
                tally, "commission/tachometer", 0.0);
}

void commission_telemetry_unknown_delay_case(std::uint64_t seed, Tally& tally) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.commission.unknown");
  const AirframeDraw a = draw_airframe(rng, seed, kMotors);
  run_and_tally(a, airframe_of(a, fmt::format("cov-unknown-{}", seed), false, DelayKnown::none, 0), seed, can_bench(),
                tally, "commission/telemetry(command->telemetry)", a.telemetry_delay_ms);
}

void commission_telemetry_declared_delay_case(std::uint64_t seed, Tally& tally) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.commission.declared");
  const AirframeDraw a = draw_airframe(rng, seed, kMotors);
  run_and_tally(a, airframe_of(a, fmt::format("cov-declared-{}", seed), false, DelayKnown::declared, 0.1), seed,
                can_bench(), tally, "commission/telemetry(declared delay)", 0.0);
}

void commission_telemetry_stored_delay_case(std::uint64_t seed, Tally& tally) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.commission.stored");
  const AirframeDraw a = draw_airframe(rng, seed, kMotors);
  const auto db = test::scratch_dir("coverage-commission-db") / "cal.sqlite";
  auto store = calibration::open_store("sqlite://" + db.string());
  // A first airframe with the same ESC model, commissioned with the tachometer, measures the delay.
  const AirframeDraw first = draw_airframe(rng, seed + 1000, kMotors);
  AirframeDraw measured = first;
  measured.esc_model = a.esc_model;
  measured.telemetry_delay_ms = a.telemetry_delay_ms;
  const json measuring = run_and_tally(
      measured, airframe_of(measured, fmt::format("cov-measure-{}", seed), true, DelayKnown::from_store, 0), seed,
      rig_bench(seed), tally, "commission/tachometer(measuring delay)", 0.0, store.get());
  for (const auto& c : measuring["results"]["calibration"]) {
    if (c["key"] == a.esc_model && c["quantity"] == "telemetry_delay_ms") {
      tally.add_interval("commission/tachometer esc telemetry_delay_ms", c["ci95_low"].get<double>(),
                         c["ci95_high"].get<double>(), a.telemetry_delay_ms);
    }
  }
  run_and_tally(a, airframe_of(a, fmt::format("cov-stored-{}", seed), false, DelayKnown::from_store, 0), seed + 1,
                can_bench(), tally, "commission/telemetry(stored delay)", 0.0, store.get());
}

}  // namespace timerig::coverage
