#pragma once
// A free-running oscillator in the simulated world: maps true (sim) time to the time its clock
// shows. local(t) = offset + t * (1 + drift) + phase wander from a random walk of frequency.
//
// The random walk is integrated on a fixed grid (1 s): the frequency deviation steps by
// N(0, random_walk_ppm * sqrt(step)) at each grid point and is constant in between, so phase is
// piecewise linear and exactly invertible. Segments are generated lazily as time advances.

#include <cstdint>
#include <vector>

#include "core/sim/rng.hpp"
#include "core/time/timestamp.hpp"

namespace timerig::sim {

struct OscillatorParams {
  double offset_s = 0.0;         ///< local - true at sim time 0
  double drift_ppm = 0.0;        ///< constant fractional frequency error
  double random_walk_ppm = 0.0;  ///< frequency noise, ppm per sqrt(second)
};

class Oscillator {
 public:
  Oscillator(OscillatorParams params, Rng rng, Duration step = seconds(1));

  /// The local clock reading (ns since the local epoch) at true time t.
  [[nodiscard]] std::int64_t local_ns(SimTime t);
  /// The true time at which the local clock reads `local`.
  [[nodiscard]] SimTime true_time(std::int64_t local);
  /// Ground truth of the instantaneous fractional frequency error at t (drift + random walk).
  [[nodiscard]] double rate_at(SimTime t);
  /// Ground truth of (local - true) at t, in nanoseconds.
  [[nodiscard]] double offset_ns_at(SimTime t);

  [[nodiscard]] const OscillatorParams& params() const { return params_; }

 private:
  // Phase wander (ns) accumulated by the random walk up to t, relative to offset + drift.
  double wander_ns(SimTime t);
  void extend_to(std::size_t segment);

  OscillatorParams params_;
  Rng rng_;
  Duration step_;
  // wander_at_[k]: accumulated wander at k*step; freq_[k]: frequency deviation during segment k.
  std::vector<double> wander_at_{0.0};
  std::vector<double> freq_;
};

}  // namespace timerig::sim
