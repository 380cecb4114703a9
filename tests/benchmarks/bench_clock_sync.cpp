// The robust clock-sync estimator against its two baselines (a plain exponential low-pass filter and
// a PX4-style Holt filter) on the same synthetic exchange traces, sent on the default schedule
// (bursts at the default rate, the fastest of each burst to the estimator): per link condition, the
// p99 of |offset - truth| over all seeds once every estimator has had time to converge
// (t >= 600 s; PX4's filter needs 500 samples), the ratios to the robust estimator's, and the cost
// of add(). The goal is a p99 of at most 25 us in every condition.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "core/stats/latency_histogram.hpp"
#include "rig/sync/make_estimator.hpp"
#include "rig/sync/sync_schedule.hpp"
#include "rig/sync/trace_replay.hpp"

using namespace timerig;
using namespace timerig::rig;

namespace {

constexpr double kFromS = 600;
constexpr int kSeeds = 8;
constexpr double kGoalP99Us = 25;

struct Condition {
  std::string name;
  TraceParams (*make)(std::uint64_t seed);
};

TraceParams spec(std::uint64_t seed) {
  TraceParams p;
  p.clock = {.offset_s = 1234.5, .drift_ppm = seed % 2 == 0 ? 50.0 : -50.0, .random_walk_ppm = 0};
  p.link.latency = microseconds(500);
  p.link.jitter = microseconds(200);
  p.link.spike_prob = 0.03;
  p.link.spike_min = milliseconds(20);
  p.link.spike_max = milliseconds(50);
  p.length = seconds(1800);
  p.rate_hz = kDefaultSyncSchedule.rate_hz;
  p.burst = kDefaultSyncSchedule.burst;
  p.burst_gap = kDefaultSyncSchedule.burst_gap;
  p.seed = seed;
  return p;
}

const std::vector<Condition>& conditions() {
  static const std::vector<Condition> all{
      {"spec (+-50 ppm, 200 us jitter, 3% spikes)", spec},
      {"spec + two 60 s bursts of 10x RTT",
       [](std::uint64_t seed) {
         TraceParams p = spec(seed);
         p.bursts = {{.start = seconds(700), .length = seconds(60), .factor = 10},
                     {.start = seconds(1300), .length = seconds(60), .factor = 10}};
         return p;
       }},
      {"spec + random-walk FM 0.03 ppm/sqrt(s)",
       [](std::uint64_t seed) {
         TraceParams p = spec(seed);
         p.clock.random_walk_ppm = 0.03;
         return p;
       }},
      {"spec + 500 us jitter + 5% loss",
       [](std::uint64_t seed) {
         TraceParams p = spec(seed);
         p.link.jitter = microseconds(500);
         p.link.loss_prob = 0.05;
         return p;
       }},
      {"spec + rig reset at 1000 s",
       [](std::uint64_t seed) {
         TraceParams p = spec(seed);
         p.resets = {seconds(1000)};
         return p;
       }},
      {"harsh (450 us, 350 us jitter, 5% 10-80 ms, 1% loss)",
       [](std::uint64_t seed) {
         TraceParams p = spec(seed);
         p.link.latency = microseconds(450);
         p.link.jitter = microseconds(350);
         p.link.spike_prob = 0.05;
         p.link.spike_min = milliseconds(10);
         p.link.spike_max = milliseconds(80);
         p.link.loss_prob = 0.01;
         return p;
       }},
  };
  return all;
}

double p99_us(std::vector<double> abs_errors) { return stats::sample_quantile(std::move(abs_errors), 0.99) / 1e3; }

}  // namespace

int main() {
  std::printf(
      "clock_sync: p99 |offset - truth| over t >= %.0f s, %d seeds x 1800 s per condition, %.0f Hz x bursts of %d"
      " (%.0f exchanges/s)\n",
      kFromS, kSeeds, kDefaultSyncSchedule.rate_hz, kDefaultSyncSchedule.burst, kDefaultSyncSchedule.exchanges_per_s());
  std::printf("%-54s %10s %10s %10s %9s %9s\n", "condition", "robust", "lowpass", "px4", "px4/rob", "lp/rob");
  double worst_px4_ratio = 1e300;
  double worst_robust_us = 0;
  std::vector<std::vector<ExchangeTrace>> traces;
  for (const Condition& c : conditions()) {
    std::vector<std::vector<double>> errors(kEstimatorKinds.size());
    traces.emplace_back();
    for (int seed = 1; seed <= kSeeds; ++seed) {
      traces.back().emplace_back(c.make(static_cast<std::uint64_t>(seed)));
      for (std::size_t k = 0; k < kEstimatorKinds.size(); ++k) {
        auto estimator = make_clock_sync_estimator(kEstimatorKinds[k]);
        const ReplayResult r = replay(*estimator, traces.back().back());
        for (const ReplayPoint& p : r.points) {
          if (p.t_s >= kFromS) {
            errors[k].push_back(std::abs(p.error_ns));
          }
        }
      }
    }
    const double robust = p99_us(errors[0]);
    const double lowpass = p99_us(errors[1]);
    const double px4 = p99_us(errors[2]);
    worst_px4_ratio = std::min(worst_px4_ratio, px4 / robust);
    worst_robust_us = std::max(worst_robust_us, robust);
    std::printf("%-54s %8.1fus %8.1fus %8.1fus %8.1fx %8.1fx\n", c.name.c_str(), robust, lowpass, px4, px4 / robust,
                lowpass / robust);
  }
  std::printf(
      "clock_sync: robust p99 error is %.1fx lower than the PX4-style filter's in the worst condition (goal 3x)\n",
      worst_px4_ratio);
  std::printf("clock_sync: worst robust p99 %.1f us (goal <= %.0f us): %s\n", worst_robust_us, kGoalP99Us,
              worst_robust_us <= kGoalP99Us ? "met" : "MISSED");

  // Cost of add(): every exchange of the first condition's traces through a fresh estimator of each
  // kind; the kinds take turns, and each keeps its best of three rounds (the machine is shared).
  std::vector<double> ns_per_add(kEstimatorKinds.size(), 1e300);
  double sink = 0;
  traces.resize(1);
  for (int round = 0; round < 3; ++round) {
    for (std::size_t k = 0; k < kEstimatorKinds.size(); ++k) {
      std::size_t n = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& per_condition : traces) {
        for (const ExchangeTrace& trace : per_condition) {
          auto estimator = make_clock_sync_estimator(kEstimatorKinds[k]);
          for (const TracePoint& tp : trace.points()) {
            sink += estimator->add(tp.exchange) ? 1 : 0;
          }
          n += trace.points().size();
          sink += static_cast<double>(estimator->estimate(trace.points().back().exchange.t4).uncertainty.count());
        }
      }
      const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                        static_cast<double>(n);
      ns_per_add[k] = std::min(ns_per_add[k], ns);
    }
  }
  std::printf(
      "clock_sync: add() robust %.0f ns, lowpass %.0f ns, px4 %.0f ns: robust costs %.0fx the PX4 filter"
      " (%.4f%% of a core at the %.0f burst picks a second it gets) [sink %.0f]\n",
      ns_per_add[0], ns_per_add[1], ns_per_add[2], ns_per_add[0] / ns_per_add[2],
      ns_per_add[0] * kDefaultSyncSchedule.rate_hz / 1e7, kDefaultSyncSchedule.rate_hz,
      static_cast<double>(static_cast<long long>(sink) % 10));
  return worst_robust_us <= kGoalP99Us ? 0 : 1;
}
