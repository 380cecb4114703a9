// Step fit vs. the textbook 63 % rise-time reading, on the same simulated telemetry steps (random
// tau 10-150 ms, dead time 0-20 ms, 50-500 Hz telemetry held 1-4 samples): accuracy of tau and
// time per motor, each printed as a ratio against the naive reading measured in this process.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "procedures/commission/fopdt_fit.hpp"
#include "tests/procedures/commission/synthetic_steps.hpp"

using namespace timerig;
using namespace timerig::commission;

int main() {
  struct Case {
    test::SyntheticActuator truth;
    std::vector<StepData> steps;
  };
  std::vector<Case> cases;
  sim::Rng rng(2026);
  for (int i = 0; i < 200; ++i) {
    const test::SyntheticActuator a{rng.uniform(0.010, 0.150), rng.uniform(0.010, 0.150), rng.uniform(0.0, 0.020)};
    const test::TelemetryShape tel{.rate_hz = rng.uniform(50, 500),
                                   .hold = 1 + static_cast<int>(rng.uniform(0, 4)),
                                   .delay = 0.0,
                                   .noise = rng.uniform(10, 60)};
    cases.push_back({a, test::telemetry_steps(a, tel, 4, 1.2, rng)});
  }
  using clock = std::chrono::steady_clock;
  double fit_err = 0;
  double naive_err = 0;
  double fit_s = 0;
  double naive_s = 0;
  int fitted = 0;
  for (const auto& c : cases) {
    auto t0 = clock::now();
    const auto naive = naive_rise_time(c.steps);
    auto t1 = clock::now();
    naive_s += std::chrono::duration<double>(t1 - t0).count();
    naive_err += std::abs(naive.tau_up / c.truth.tau_up - 1) + std::abs(naive.tau_down / c.truth.tau_down - 1);
    t0 = clock::now();
    const auto fit = fit_fopdt(c.steps);
    t1 = clock::now();
    fit_s += std::chrono::duration<double>(t1 - t0).count();
    fit_err += std::abs(fit.tau_up.value / c.truth.tau_up - 1) + std::abs(fit.tau_down.value / c.truth.tau_down - 1);
    ++fitted;
  }
  const double n = 2.0 * fitted;
  std::printf("bench_commission_fit: %d motors, 8 steps each\n", fitted);
  std::printf("  mean |tau error|: fit %.2f %%, naive 63%% rise %.2f %%  -> error ratio fit/naive = %.3f\n",
              100 * fit_err / n, 100 * naive_err / n, fit_err / naive_err);
  std::printf("  time per motor: fit %.1f us, naive %.1f us  -> time ratio fit/naive = %.1f\n", 1e6 * fit_s / fitted,
              1e6 * naive_s / fitted, fit_s / naive_s);
  return 0;
}
