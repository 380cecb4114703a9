#pragma once
// Random truths of a simulated rig for the coverage cases: its oscillator and its link, drawn from
// wide ranges under a seed, and the bench YAML that declares them.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "core/sim/rng.hpp"
#include "tests/support/scratch_dir.hpp"

namespace timerig::coverage {

struct SimRigTruth {
  double offset_s = 0;
  double drift_ppm = 0;
  double random_walk_ppm = 0;
  double latency_us = 400;
  double jitter_us = 200;
  double spike_prob = 0;
  double spike_min_ms = 10;
  double spike_max_ms = 80;
  double asymmetry_us = 0;
  double loss_prob = 0;
  double corrupt_prob = 0;
  double rx_latency_timer_ms = 0;  ///< 0: no USB-UART bridge
};

/// Log-uniform in [lo, hi].
inline double log_uniform(sim::Rng& rng, double lo, double hi) {
  return std::exp(rng.uniform(std::log(lo), std::log(hi)));
}

struct DrawOptions {
  /// Chance of a USB-UART bridge's latency timer on the rig -> host path.
  double bridge_prob = 0.25;
  /// Chance of a link asymmetry (else none), and its largest magnitude.
  double asymmetry_prob = 0.5;
  double max_asymmetry_us = 300;
};

/// Oscillators from a TCXO to a poor crystal; links from a quiet USB cable to a congested hub.
inline SimRigTruth draw_sim_rig(sim::Rng& rng, const DrawOptions& o = {}) {
  SimRigTruth t;
  t.offset_s = rng.uniform(-5000, 5000);
  t.drift_ppm = rng.uniform(-100, 100);
  t.random_walk_ppm = log_uniform(rng, 1e-4, 0.03);
  t.latency_us = rng.uniform(100, 800);
  t.jitter_us = log_uniform(rng, 20, 500);
  t.spike_prob = rng.uniform(0, 0.06);
  t.spike_min_ms = rng.uniform(5, 20);
  t.spike_max_ms = t.spike_min_ms + rng.uniform(0, 60);
  t.loss_prob = rng.uniform(0, 0.03);
  t.corrupt_prob = rng.uniform(0, 0.005);
  if (rng.bernoulli(o.asymmetry_prob)) {
    t.asymmetry_us = rng.uniform(-std::min(o.max_asymmetry_us, t.latency_us), o.max_asymmetry_us);
  }
  if (rng.bernoulli(o.bridge_prob)) {
    const double timers_ms[] = {1, 2, 4, 8, 16};
    t.rx_latency_timer_ms = timers_ms[rng.next_u64() % 5];
  }
  return t;
}

/// The `rig:` section of a bench with this truth (`converge_us` as declared).
inline std::string sim_rig_yaml(const SimRigTruth& t, double converge_us) {
  return fmt::format(
      "rig:\n  driver: sim\n  serial: SIM-COVERAGE\n  converge_us: {}\n  mock:\n    offset_s: {}\n    drift_ppm: {}\n"
      "    random_walk_ppm: {}\n    link: {{latency_us: {}, jitter_us: {}, spike_prob: {}, spike_ms: [{}, {}],"
      " asymmetry_us: {}, loss_prob: {}, corrupt_prob: {}, rx_latency_timer_ms: {}}}\n",
      converge_us, t.offset_s, t.drift_ppm, t.random_walk_ppm, t.latency_us, t.jitter_us, t.spike_prob, t.spike_min_ms,
      t.spike_max_ms, t.asymmetry_us, t.loss_prob, t.corrupt_prob, t.rx_latency_timer_ms);
}

/// The `rig:` section of a rig that a case measures something else through (an LED output, a
/// trigger, a tachometer capture): a link of random quality with no loss (the rig client sends a
/// pulse request or an input's configuration once, so a lost one fails the run), no asymmetry and
/// no bridge (which the sync's one sigma excludes by its definition; only its error bound speaks
/// to them), converged as the clock-sync case declares without a bridge.
inline std::string lossless_sim_rig_yaml(sim::Rng& rng) {
  SimRigTruth t = draw_sim_rig(rng, {.bridge_prob = 0, .asymmetry_prob = 0});
  t.loss_prob = 0;
  t.corrupt_prob = 0;
  return sim_rig_yaml(t, 30);
}

/// Writes a bench file into this process's scratch directory and returns its path.
inline std::string write_coverage_bench(const std::string& name, const std::string& yaml) {
  static const std::filesystem::path dir = test::scratch_dir("coverage");
  const auto path = dir / (name + ".yaml");
  std::ofstream(path) << yaml;
  return path.string();
}

}  // namespace timerig::coverage
