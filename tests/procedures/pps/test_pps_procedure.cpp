#include <catch2/catch.hpp>

#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "procedures/pps/pps_procedure.hpp"
#include "tests/support/bench_file.hpp"
#include "tests/support/schema.hpp"

using namespace timerig;

namespace {

struct Truth {
  double gps_jitter_ns = 200;
  double host_jitter_ns = 300;
  double drift_ppm = 23.0;
  double random_walk_ppm = 0.0;
  double asymmetry_us = 0;
  double tick_ns = 0;
  double host_latency_ns = 2000;
  /// The bench's `pps.host_latency_us` (none: not declared).
  std::optional<double> declared_host_latency_us;
};

std::string bench_yaml(const Truth& t) {
  const std::string quant =
      t.tick_ns > 0 ? fmt::format(", quantization: {{tick_ns: {}, receiver_drift_ppm: 3.1}}", t.tick_ns) : "";
  const std::string declared =
      t.declared_host_latency_us ? fmt::format("  host_latency_us: {}\n", *t.declared_host_latency_us) : "";
  return fmt::format(R"(bench: pps-test
seed: 11
rig:
  driver: sim
  serial: SIM-RIG-PPS
  mock:
    offset_s: 12.5
    drift_ppm: {}
    random_walk_ppm: {}
    timer_hz: 100000000
    link: {{latency_us: 400, jitter_us: 200, spike_prob: 0.03, spike_ms: [20, 50], asymmetry_us: {}, loss_prob: 0.005}}
pps:
  driver: mock
  rig_channel: 0
{}  mock: {{jitter_ns: {}, missed_at_s: [37], spurious_at_s: [81.4], host: {{latency_ns: {}, jitter_ns: {}}}{}}}
)",
                     t.drift_ppm, t.random_walk_ppm, t.asymmetry_us, declared, t.gps_jitter_ns, t.host_latency_ns,
                     t.host_jitter_ns, quant);
}

nlohmann::json run(const std::string& tag, const Truth& t, Duration duration, bool apply = false,
                   const std::string& estimator = "robust", std::optional<std::uint64_t> seed = std::nullopt) {
  Session session(SessionOptions{.bench_path = test::write_bench(tag, bench_yaml(t)), .out_dir = "/tmp", .seed = seed});
  pps::PpsOptions o;
  o.duration = duration;
  o.apply_asymmetry = apply;
  o.estimator = estimator;
  return pps::run_pps(session, o).to_json();
}

const nlohmann::json& source(const nlohmann::json& record, const std::string& clock) {
  for (const auto& s : record["results"]["sources"]) {
    if (s["clock"] == clock) {
      return s;
    }
  }
  FAIL("no source with clock " << clock);
  return record;
}

}  // namespace

TEST_CASE("mock PPS with jitter, a missed and a spurious pulse: period, jitter p99 and ppm recovered") {
  const Truth t;
  const auto rec = run("jitter", t, seconds(300));
  const auto& host = source(rec, "host");
  const auto& rig = source(rec, "rig");
  for (const auto* s : {&host, &rig}) {
    // Counted, not averaged in: one of each. The run starts just after t = 0 (once the rig has
    // answered hello), so the pulses of 1 s .. 300 s fall in it: 300 minus the missed one are
    // accepted (or lost on the rig's link: the rig observer says which gaps were its own).
    CHECK((*s)["missed_pulses"] == 1);
    CHECK((*s)["spurious_pulses"] == 1);
    CHECK((*s)["pulses"].get<int>() + (*s)["pulses_lost_by_observer"].get<int>() == 300 - 1);
  }
  CHECK(host["pulses_lost_by_observer"] == 0);
  // The rig's edge reports cross a link that loses 0.5 % of its messages: the numbering shows it.
  CHECK(rig["pulses_lost_by_observer"] == rig["lost_edges"]);
  CHECK(rec["results"]["missed_pulses"] == 1);
  CHECK(rec["results"]["spurious_pulses"] == 1);
  // Host clock is true time in the sim: the period is 1 s within 3 ns (sigma ~ 0.7 ns here).
  CHECK(std::abs(host["period_ns"].get<double>() - 1e9) < 3.0);
  // |residual| p99 of normal noise is 2.576 sigma; GPS and host-stamping jitter add in quadrature.
  const double host_p99_truth = 2.576 * std::hypot(t.gps_jitter_ns, t.host_jitter_ns);
  CHECK(host["jitter_ns"]["p99"].get<double>() == Approx(host_p99_truth).epsilon(0.20));
  const double rig_p99_truth = 2.576 * t.gps_jitter_ns;  // the rig's capture adds no noise of its own
  CHECK(rig["jitter_ns"]["p99"].get<double>() == Approx(rig_p99_truth).epsilon(0.20));
  // The rig oscillator against GPS within 0.005 ppm (5 ns/s).
  CHECK(std::abs(rig["frequency_offset_ppm"].get<double>() - t.drift_ppm) < 0.005);
  CHECK(std::abs(rec["results"]["oscillator_ppm"]["value"].get<double>() - t.drift_ppm) < 0.005);
  // White phase noise of the GPS pulses: ADEV(1 s) = sqrt(3) * sigma_x.
  const auto adev1 = rig["adev"][0];
  CHECK(adev1["tau_s"] == 1.0);
  CHECK(adev1["adev"].get<double>() == Approx(std::sqrt(3.0) * t.gps_jitter_ns * 1e-9).epsilon(0.15));
  // The calibration value for the rig unit, and a valid record.
  const auto& cal = rec["results"]["calibration"][0];
  CHECK(cal["kind"] == "rig_unit");
  CHECK(cal["key"] == "SIM-RIG-PPS");
  CHECK(cal["quantity"] == "oscillator_ppm");
  CHECK(test::validate_record_json(rec, "pps") == 0);
}

TEST_CASE("the sync truth check recovers a 300 us link asymmetry within 30 us") {
  Truth t;
  t.asymmetry_us = 300;
  const auto rec = run("asym", t, seconds(600), /*apply=*/true);
  const double a = rec["results"]["asymmetry_us"]["value"].get<double>();
  CHECK(std::abs(a - 300.0) < 30.0);
  // The uncorrected estimator is off by half the asymmetry; the correction removes that bias.
  const auto& sync = rec["results"]["sync_truth"];
  CHECK(sync["residual_mean_us"].get<double>() == Approx(150.0).margin(15.0));
  CHECK(sync["corrected_residual_p99_us"].get<double>() < sync["residual_p99_us"].get<double>() - 50.0);
  // Not one lucky seed: the sim rig's link draws differently under each.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    CAPTURE(seed);
    const auto r = run("asym-seed", t, seconds(600), false, "robust", seed);
    CHECK(std::abs(r["results"]["asymmetry_us"]["value"].get<double>() - 300.0) < 30.0);
    CHECK(r["results"]["missed_pulses"] == 1);
  }
}

TEST_CASE("the host's declared PPS stamping latency is subtracted, not taken for link asymmetry") {
  Truth t;
  t.asymmetry_us = 300;
  t.host_latency_ns = 20000;  // an interrupt-driven /dev/pps input 20 us late
  t.declared_host_latency_us = 20;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    CAPTURE(seed);
    const auto rec = run("host-latency", t, seconds(600), /*apply=*/true, "robust", seed);
    const auto& asym = rec["results"]["asymmetry_us"];
    // Counted as asymmetry, 20 us of latency would read as 340 us.
    CHECK(std::abs(asym["value"].get<double>() - 300.0) < 15.0);
    // The declared latency's sigma (half of it by default) is in the asymmetry's: 2 * 10 us at least.
    CHECK(asym["uncertainty_us"].get<double>() >= 20.0);
    const auto& sync = rec["results"]["sync_truth"];
    CHECK(sync["host_latency_us"].get<double>() == 20.0);
    CHECK(sync["host_latency_sigma_us"].get<double>() == 10.0);
    // --apply-asymmetry carries the corrected value: the corrected residuals centre on zero.
    CHECK(sync["applied_asymmetry_us"].get<double>() == asym["value"].get<double>());
    CHECK(sync["error_bound_violations"] == 0);
    CHECK(sync["residual_correlation_edges"].get<double>() > 1.0);  // consecutive residuals share a fit
  }
}

TEST_CASE("the sync truth check works with another estimator, and exposes a biased one") {
  Truth t;
  t.asymmetry_us = 300;
  const auto min_rtt = run("asym-min-rtt", t, seconds(600), false, "min-rtt");
  CHECK(min_rtt["results"]["sync_truth"]["estimator"] == "min-rtt");
  CHECK(std::abs(min_rtt["results"]["asymmetry_us"]["value"].get<double>() - 300.0) < 30.0);
  // A plain low-pass of every exchange lets RTT spikes through: its error against PPS truth is
  // more than the link asymmetry alone, and the check says so instead of assuming it away.
  const auto lowpass = run("asym-lowpass", t, seconds(600), false, "lowpass");
  CHECK(std::abs(lowpass["results"]["asymmetry_us"]["value"].get<double>() - 300.0) > 30.0);
}

TEST_CASE("the sync truth check finds no asymmetry on a symmetric link") {
  const auto rec = run("noasym", Truth{}, seconds(600));
  CHECK(std::abs(rec["results"]["asymmetry_us"]["value"].get<double>()) < 30.0);
}

TEST_CASE("reported quantization error is corrected (sawtooth removed from the jitter)") {
  Truth t;
  t.gps_jitter_ns = 20;
  t.host_jitter_ns = 0;
  t.tick_ns = 2000;  // a coarse receiver tick: up to 2 µs of sawtooth
  const auto rec = run("quant", t, seconds(200));
  const auto& rig = source(rec, "rig");
  REQUIRE(rig["quantization_corrected"] == true);
  const double corrected = rig["jitter_rms_ns"].get<double>();
  const double uncorrected = rig["jitter_rms_uncorrected_ns"].get<double>();
  CHECK(uncorrected > 400.0);  // a uniform 2 µs sawtooth has 577 ns rms
  CHECK(corrected == Approx(t.gps_jitter_ns).epsilon(0.3));
  CHECK(source(rec, "host")["quantization_corrected"] == true);
}
