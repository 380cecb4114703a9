// Coverage of `timerig sync` on a simulated rig with random truths: the offset's one sigma (which
// excludes the link asymmetry, so it is judged against the offset a symmetric path would give:
// truth + asymmetry / 2), the drift's one sigma, and the error bound, which must hold in every
// converged second whatever the asymmetry, also behind a USB-UART bridge's latency timer.

#include <cmath>
#include <string>

#include "procedures/clock_sync/clock_sync.hpp"
#include "tests/coverage/coverage_tally.hpp"
#include "tests/coverage/sim_rig_truth.hpp"

namespace timerig::coverage {

namespace {

constexpr Duration kRun = seconds(240);
// Seconds judged per run for the sigma rows: far enough apart that the estimator's errors at them
// are nearly independent (a fit window is at most two minutes long).
constexpr int kJudgedSeconds = 3;

}  // namespace

void run_clock_sync_case(std::uint64_t seed, Tally& tally) {
  sim::Rng rng = sim::Rng::stream(seed, "coverage.clock_sync");
  const SimRigTruth truth = draw_sim_rig(rng);
  const bool bridge = truth.rx_latency_timer_ms > 0;
  // A bench behind a UART bridge declares a gate it can reach, as qemu.yaml does.
  const double converge_us = bridge ? 2000 : 30;
  const std::string bench =
      write_coverage_bench("clock-sync", "bench: coverage-clock-sync\n" + sim_rig_yaml(truth, converge_us));
  Session session(SessionOptions{.bench_path = bench, .out_dir = "/tmp", .seed = seed, .quiet = true});
  procedures::SyncOptions options;
  options.duration = kRun;
  const procedures::SyncRun run = procedures::run_clock_sync(session, options);

  for (const procedures::SyncSecond& s : run.seconds) {
    if (s.converged && s.truth_offset_us && s.error_bound_us) {
      tally.add_hard_bound("clock_sync error_bound_us (every converged s)", s.offset_us, *s.error_bound_us,
                           *s.truth_offset_us);
    }
  }
  const std::size_t n = run.seconds.size();
  for (int k = 1; k <= kJudgedSeconds; ++k) {
    const procedures::SyncSecond& s = run.seconds[n * static_cast<std::size_t>(k) / (kJudgedSeconds + 1)];
    if (!s.converged || !s.truth_offset_us || !s.truth_drift_ppm) {
      continue;
    }
    // Behind a bridge the replies wait for its timer: an asymmetry of unknown size, which the
    // one sigma excludes by its definition; only the bound speaks to it.
    if (!bridge) {
      tally.add_sigma("clock_sync offset_us (1 sigma, excl. asymmetry)", s.offset_us, s.uncertainty_us,
                      *s.truth_offset_us + truth.asymmetry_us / 2.0);
    }
    tally.add_sigma("clock_sync drift_ppm", s.drift_ppm, s.drift_sigma_ppm, *s.truth_drift_ppm);
  }
}

}  // namespace timerig::coverage
