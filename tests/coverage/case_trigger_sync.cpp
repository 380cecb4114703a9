// Coverage of trigger-sync's published quantities: a triggered mock camera with a random clock
// (offset, drift), trigger delay, jitter and latch jitter, fired by a simulated rig on a link of
// random quality, through the real procedure.

#include "tests/coverage/case_trigger_sync.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "core/sim/oscillator.hpp"
#include "core/sim/rng.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "tests/coverage/sim_rig_truth.hpp"
#include "tests/support/scratch_dir.hpp"

namespace timerig::coverage {

void trigger_sync_case(std::uint64_t seed, Tally& tally) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.trigger_sync");
  const double offset_s = rng.uniform(-1000, 1000);
  const double drift_ppm = rng.uniform(-80, 80);
  const double jitter_us = std::exp(rng.uniform(std::log(0.1), std::log(3.0)));
  // A delay well clear of zero, so that the camera's clamp at zero leaves its mean alone.
  const double delay_us = std::max(5.0 * jitter_us, rng.uniform(2, 60));
  const double latch_jitter_us = rng.uniform(0.02, 0.5);
  const std::string rig = lossless_sim_rig_yaml(rng);
  const std::string yaml = fmt::format(R"(bench: coverage-trigger
seed: {}
{}trigger: {{driver: rig, channel: 1}}
camera:
  driver: mock
  model: cov-cam
  mock:
    exposure_us: {:.0f}
    height: 480
    line_time_us: {:.1f}
    drop_prob: {:.3f}
    clock: {{offset_s: {:.6f}, drift_ppm: {:.3f}}}
    trigger: {{delay_us: {:.3f}, jitter_us: {:.3f}, latch_jitter_us: {:.3f}}}
)",
                                       seed, rig, rng.uniform(1000, 8000), rng.uniform(5, 40), rng.uniform(0, 0.05),
                                       offset_s, drift_ppm, delay_us, jitter_us, latch_jitter_us);
  const auto path = test::scratch_dir(fmt::format("coverage-trigger-{}", seed)) / "bench.yaml";
  std::ofstream(path) << yaml;
  SessionOptions so;
  so.bench_path = path.string();
  so.seed = seed;
  so.quiet = true;
  so.out_dir = path.parent_path().string();
  Session session(so);
  procedures::trigger_sync::TriggerSyncOptions options;
  options.triggers = 200;
  options.rate_hz = 20;
  const auto rec = procedures::trigger_sync::run(session, options).to_json();
  if (rec["outcome"] != "pass") {
    throw std::runtime_error(fmt::format("trigger-sync coverage seed {}: {}", seed, rec.dump()));
  }
  const auto& r = rec["results"];
  const auto& clock = r["camera_clock"];
  // The camera's oscillator without noise: its offset at the fit's reference time is exact.
  sim::Oscillator truth({offset_s, drift_ppm, 0.0}, sim::Rng(0));
  const SimTime reference = SimTime::from_ns(std::llround(clock["reference_host_s"].get<double>() * 1e9));
  tally.add_sigma("trigger_sync camera clock offset_us", clock["offset_us"]["value"].get<double>(),
                  clock["offset_us"]["uncertainty_us"].get<double>(), truth.offset_ns_at(reference) * 1e-3);
  tally.add_sigma("trigger_sync camera clock drift_ppm", clock["drift_ppm"]["value"].get<double>(),
                  clock["drift_ppm"]["uncertainty_ppm"].get<double>(), drift_ppm);
  // The camera latches the trigger edge with its own jitter: the delays it reports spread by both.
  const double latched_jitter_us = std::hypot(jitter_us, latch_jitter_us);
  for (const auto& c : r["calibration"]) {
    if (c["quantity"] == "trigger_delay_us") {
      tally.add_sigma("trigger_sync trigger_delay_us", c["value"].get<double>(), c["uncertainty"].get<double>(),
                      delay_us);
    }
    if (c["quantity"] == "trigger_jitter_us") {
      tally.add_sigma("trigger_sync trigger_jitter_us", c["value"].get<double>(), c["uncertainty"].get<double>(),
                      latched_jitter_us);
    }
  }
}

}  // namespace timerig::coverage
