// Coverage of the clock sync on a real link: exchange traces recorded from the rig firmware in QEMU
// (fixtures/traces/qemu/, `timerig sync --bench fixtures/benches/qemu.yaml --exchanges-csv`), idle
// and with the host busy, replayed through the rig's estimator as `timerig sync` runs it. QEMU's
// TIM2 counts QEMU's virtual clock, which follows the host's monotonic clock: the true drift is 0
// and the true offset constant for a run, while the UART's delays come from the host's real
// scheduler. So each second's offset is judged against the run's best constant (the median offset
// sample of its fastest 5 % of exchanges), its drift against 0. Each trial is a stretch of one
// trace, from a start the seed picks.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/sim/rng.hpp"
#include "rig/sync/burst_selector.hpp"
#include "rig/sync/error_bound.hpp"
#include "rig/sync/exchange_csv.hpp"
#include "rig/sync/offset_sample.hpp"
#include "rig/sync/robust_estimator.hpp"
#include "rig/sync/sync_schedule.hpp"
#include "tests/coverage/coverage_tally.hpp"
#include "tests/support/paths.hpp"

namespace timerig::coverage {

using namespace timerig::rig;

namespace {

struct RecordedTrace {
  const char* file;
  int burst;  ///< exchanges a burst the run was recorded with
};

// Recorded with `timerig sync --bench fixtures/benches/qemu.yaml --rate R --burst 1 --acquire-rate 0
// --exchanges-csv F`; "busy" had two CPU hogs beside QEMU on a shared two-core machine.
constexpr RecordedTrace kTraces[] = {
    {"fixtures/traces/qemu/idle-2hz.csv", 1},
    {"fixtures/traces/qemu/idle-10hz.csv", 1},
    {"fixtures/traces/qemu/busy-4hz.csv", 1},
};
// fixtures/benches/qemu.yaml's converge_us.
constexpr Duration kQemuConvergeSigma = microseconds(1000);
constexpr Duration kStretch = seconds(120);
constexpr int kJudgedSeconds = 3;

struct LoadedTrace {
  std::vector<SyncExchange> exchanges;
  double constant_ns = 0;
};

double run_constant_ns(const std::vector<SyncExchange>& exchanges) {
  std::vector<const SyncExchange*> by_rtt;
  for (const auto& x : exchanges) {
    by_rtt.push_back(&x);
  }
  std::sort(by_rtt.begin(), by_rtt.end(), [](const auto* a, const auto* b) { return a->rtt() < b->rtt(); });
  by_rtt.resize(std::max<std::size_t>(1, by_rtt.size() / 20));
  std::vector<double> samples;
  for (const auto* x : by_rtt) {
    samples.push_back(static_cast<double>(offset_sample_ns(*x)));
  }
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(samples.size() / 2), samples.end());
  return samples[samples.size() / 2];
}

const LoadedTrace& load(std::size_t index) {
  static std::vector<LoadedTrace> loaded = [] {
    std::vector<LoadedTrace> out;
    for (const RecordedTrace& t : kTraces) {
      LoadedTrace l;
      l.exchanges = read_exchanges_csv(test::source_path(t.file));
      l.constant_ns = run_constant_ns(l.exchanges);
      out.push_back(std::move(l));
    }
    return out;
  }();
  return loaded[index];
}

}  // namespace

void run_qemu_traces_case(std::uint64_t seed, Tally& tally) {
  const std::size_t index = static_cast<std::size_t>(seed - 1) % std::size(kTraces);
  const LoadedTrace& trace = load(index);
  const auto& xs = trace.exchanges;
  sim::Rng rng = sim::Rng::stream(seed, "coverage.qemu_traces");
  const HostTime first = xs.front().t1;
  const Duration span = xs.back().t4 - first;
  const Duration latest_start = std::max(Duration{0}, span - kStretch);
  const HostTime start = first + from_seconds(rng.uniform(0, to_seconds(latest_start)));

  RobustConfig config;
  config.converge_sigma = kQemuConvergeSigma;
  RobustEstimator estimator(config);
  SyncErrorBound bound;
  BurstSelector bursts(kTraces[index].burst, kDefaultSyncSchedule.burst_gap);
  auto i = static_cast<std::size_t>(
      std::lower_bound(xs.begin(), xs.end(), start, [](const SyncExchange& x, HostTime t) { return x.t1 < t; }) -
      xs.begin());
  const auto seconds_in_stretch = static_cast<int>(std::min(to_seconds(kStretch), to_seconds(xs.back().t4 - start)));
  for (int k = 1; k <= seconds_in_stretch; ++k) {
    // The second is published once every exchange that came back before it has been taken.
    const HostTime now = start + seconds(k);
    for (; i < xs.size() && xs[i].t4 <= now; ++i) {
      bound.add(xs[i]);
      for (const BurstPick& pick : bursts.offer(xs[i])) {
        estimator.add(pick.fastest);
      }
    }
    const SyncEstimate e = estimator.estimate(now);
    if (!e.converged) {
      continue;
    }
    const double offset_ns = static_cast<double>(e.model.offset_at(now).count());
    if (const auto b = bound.at(e, now)) {
      tally.add_hard_bound("qemu error_bound_us vs the run's constant", offset_ns, static_cast<double>(b->count()),
                           trace.constant_ns);
    }
    if (k % (seconds_in_stretch / (kJudgedSeconds + 1) + 1) == 0) {
      tally.add_sigma("qemu offset_us (1 sigma, vs the run's constant)", offset_ns,
                      static_cast<double>(e.uncertainty.count()), trace.constant_ns);
      tally.add_sigma("qemu drift_ppm (truth 0)", e.model.rate_ppm(), e.model.rate_sigma() * 1e6, 0.0);
    }
  }
}

}  // namespace timerig::coverage
