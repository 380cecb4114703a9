#pragma once
// Steps of a first-order-plus-dead-time actuator observed like ESC telemetry (sampled on a clock
// of random phase, held for several samples, delivered late, noisy) or like a tachometer
// (per-interval mean speeds), straight from the closed form: ground truth for the fit's tests
// and benchmark.

#include <cmath>
#include <vector>

#include "core/sim/rng.hpp"
#include "procedures/commission/fopdt_fit.hpp"

namespace timerig::test {

struct SyntheticActuator {
  double tau_up = 0.03;
  double tau_down = 0.05;
  double dead_time = 0.006;
};

struct TelemetryShape {
  double rate_hz = 200;
  int hold = 3;
  double delay = 0.004;
  double noise = 40;
};

/// Levels alternate low/high: `pairs` steps up and as many down, each held `hold_s`.
inline std::vector<procedures::commission::StepData> telemetry_steps(const SyntheticActuator& a,
                                                                     const TelemetryShape& tel, int pairs,
                                                                     double hold_s, sim::Rng& rng) {
  std::vector<procedures::commission::StepData> out;
  const double period = 1.0 / tel.rate_hz;
  for (int i = 0; i < 2 * pairs; ++i) {
    const bool up = i % 2 == 0;
    const procedures::commission::StepLevels lv{up ? 4000.0 : 7000.0, up ? 7000.0 : 4000.0};
    const double tau = up ? a.tau_up : a.tau_down;
    procedures::commission::StepData st{up, {}};
    const double phase = rng.uniform(0, period);
    double held = 0;
    int k = 0;
    for (double t = -0.3 + phase; t < hold_s - tel.delay; t += period, ++k) {
      if (k % tel.hold == 0) {
        held = std::round(procedures::commission::fopdt_point(lv, tau, a.dead_time, t) + rng.normal(0, tel.noise));
      }
      const double stamp = t + tel.delay;
      if (st.samples.empty() || st.samples.back().value != held) {  // first of each hold, as received
        st.samples.push_back({stamp, stamp, held});
      }
    }
    out.push_back(std::move(st));
  }
  return out;
}

/// Per-revolution mean speeds with `jitter_s` on every edge stamp.
inline std::vector<procedures::commission::StepData> tachometer_steps(const SyntheticActuator& a, int pairs,
                                                                      double hold_s, double jitter_s, sim::Rng& rng) {
  std::vector<procedures::commission::StepData> out;
  for (int i = 0; i < 2 * pairs; ++i) {
    const bool up = i % 2 == 0;
    const procedures::commission::StepLevels lv{up ? 4000.0 : 7000.0, up ? 7000.0 : 4000.0};
    const double tau = up ? a.tau_up : a.tau_down;
    procedures::commission::StepData st{up, {}};
    // Revolution boundaries from the speed by small time steps (fine enough to be exact here).
    double t = -0.3 + rng.uniform(0, 0.01);
    double revs = 0;
    double last_edge = t + rng.normal(0, jitter_s);
    const double dt = 1e-5;
    while (t < hold_s) {
      const double before = revs;
      revs += procedures::commission::fopdt_mean(lv, tau, a.dead_time, t, t + dt) / 60.0 * dt;
      t += dt;
      if (std::floor(revs) > std::floor(before)) {
        const double frac = (std::floor(revs) - before) / (revs - before);
        const double edge = t - dt + frac * dt + rng.normal(0, jitter_s);
        st.samples.push_back({last_edge, edge, 60.0 / (edge - last_edge)});
        last_edge = edge;
      }
    }
    out.push_back(std::move(st));
  }
  return out;
}

}  // namespace timerig::test
