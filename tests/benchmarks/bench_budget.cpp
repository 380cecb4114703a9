// Budget composition: the grid convolution of the UAV budget against its baseline, a Monte Carlo
// sum of the same stages with one million draws (about the sample count whose p99 is as precise,
// ±0.2 %, as the grid's). Prints both p99s and the time ratio.

#include <chrono>
#include <cstdio>

#include "core/sim/rng.hpp"
#include "core/stats/latency_histogram.hpp"
#include "reports/budget.hpp"
#include "timerig_version.hpp"

using namespace timerig;

int main() {
  const auto spec = reports::load_budget(std::string(kSourceDir) + "/fixtures/budgets/uav-obstacle-avoidance.yaml");
  using clock = std::chrono::steady_clock;

  const auto t0 = clock::now();
  auto rng = sim::Rng::stream(1, "bench-budget");
  stats::LatencyHistogram h;
  for (int i = 0; i < 1000000; ++i) {
    Duration total{0};
    for (const auto& s : spec.stages) {
      total += s.distribution->sample(rng);
    }
    h.add(total);
  }
  const double mc_p99 = h.quantile_ns(0.99) * 1e-6;
  const auto t1 = clock::now();
  constexpr int kRepeats = 5;
  double grid_p99 = 0;
  for (int i = 0; i < kRepeats; ++i) {
    grid_p99 = reports::compose(spec).p99_ms;
  }
  const auto t2 = clock::now();
  const double mc_s = std::chrono::duration<double>(t1 - t0).count();
  const double grid_s = std::chrono::duration<double>(t2 - t1).count() / kRepeats;
  std::printf("budget p99: grid convolution %.3f ms, Monte Carlo (1e6 draws) %.3f ms\n", grid_p99, mc_p99);
  std::printf("bench_budget: convolution takes %.3f of the Monte Carlo baseline's time (%.1f ms vs %.1f ms)\n",
              grid_s / mc_s, grid_s * 1e3, mc_s * 1e3);
  return 0;
}
