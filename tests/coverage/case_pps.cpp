// Coverage of `timerig pps` on a simulated bench with random truths: the link asymmetry the sync
// truth check measures (with a host PPS input whose stamping latency is declared by the bench up
// to its declared sigma) and the rig oscillator's frequency against GPS.

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "core/sim/oscillator.hpp"
#include "procedures/pps/pps_procedure.hpp"
#include "tests/coverage/coverage_tally.hpp"
#include "tests/coverage/sim_rig_truth.hpp"

namespace timerig::coverage {

namespace {

constexpr int kRunS = 300;

/// The rig oscillator's mean frequency error over the run as a least-squares line through its true
/// offset at the whole seconds the pulses mark (what a pulse-train fit estimates), in ppm.
double true_mean_rate_ppm(const SimRigTruth& t, std::uint64_t seed, int first_s, int last_s) {
  // The same stream the sim rig draws its oscillator from: the same random walk.
  sim::Oscillator osc({t.offset_s, t.drift_ppm, t.random_walk_ppm}, sim::Rng::stream(seed, "rig.oscillator"));
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  double n = 0;
  for (int k = first_s; k <= last_s; ++k) {
    const double y = osc.offset_ns_at(SimTime::from_epoch(seconds(k)));
    sx += k;
    sy += y;
    sxx += static_cast<double>(k) * k;
    sxy += k * y;
    n += 1;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx) * 1e-3;  // ns per s -> ppm
}

}  // namespace

void run_pps_case(std::uint64_t seed, Tally& tally) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.pps");
  // A bridge's timer is an asymmetry of its own whose size depends on which replies the estimator
  // picks: the truth check measures it, but the link's asymmetry_us would not be its truth.
  SimRigTruth rig = draw_sim_rig(rng, {.bridge_prob = 0, .asymmetry_prob = 0.8, .max_asymmetry_us = 400});
  // The host's PPS input: a declared stamping latency with its sigma, and the latency it really has.
  const double declared_us = rng.uniform(0, 40);
  const double declared_sigma_us = rng.bernoulli(0.5) ? declared_us / 2 : rng.uniform(0.2, 5);
  const double true_latency_us = std::max(0.0, declared_us + rng.normal(0, declared_sigma_us));
  const double host_jitter_ns = rng.uniform(0, 2000);
  const double gps_jitter_ns = log_uniform(rng, 5, 200);
  const std::string yaml =
      "bench: coverage-pps\n" + sim_rig_yaml(rig, 30) +
      fmt::format(
          "pps:\n  driver: mock\n  rig_channel: 0\n  host_latency_us: {}\n  host_latency_sigma_us: {}\n"
          "  mock: {{jitter_ns: {}, host: {{latency_ns: {}, jitter_ns: {}}}}}\n",
          declared_us, declared_sigma_us, gps_jitter_ns, true_latency_us * 1e3, host_jitter_ns);
  Session session(
      SessionOptions{.bench_path = write_coverage_bench("pps", yaml), .out_dir = "/tmp", .seed = seed, .quiet = true});
  pps::PpsOptions options;
  options.duration = seconds(kRunS);
  const nlohmann::json record = pps::run_pps(session, options).to_json();
  const nlohmann::json& results = record.at("results");

  if (results.contains("asymmetry_us")) {
    tally.add_sigma("pps asymmetry_us", results["asymmetry_us"]["value"].get<double>(),
                    results["asymmetry_us"]["uncertainty_us"].get<double>(), rig.asymmetry_us);
  }
  if (results.contains("oscillator_ppm")) {
    tally.add_sigma("pps oscillator_ppm", results["oscillator_ppm"]["value"].get<double>(),
                    results["oscillator_ppm"]["uncertainty_ppm"].get<double>(),
                    true_mean_rate_ppm(rig, seed, 1, kRunS - 1));
  }
}

}  // namespace timerig::coverage
