#pragma once
// Synthetic ping-pong traces with ground truth, for tests and benchmarks of the estimators.
//
// The rig's clock is a core/sim Oscillator against true time (host time == true time here); the
// link adds per direction a base latency plus a non-negative queueing delay (exponential with mean
// `jitter`), occasionally a spike on one direction, a constant extra host->rig delay (asymmetry,
// which no estimator can observe) and losses. Bursts multiply both directions' delays for a while;
// resets restart the rig's counter at zero. Exchanges go `burst` at a time, `rate_hz` times a second.
// Everything is drawn from one seeded stream.

#include <cstdint>
#include <vector>

#include "core/sim/oscillator.hpp"
#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

struct LinkParams {
  Duration latency = microseconds(500);  ///< base one-way delay
  Duration jitter = microseconds(200);   ///< mean of the exponential queueing delay, per direction
  double spike_prob = 0.0;               ///< chance that an exchange carries a spike
  Duration spike_min = milliseconds(20);
  Duration spike_max = milliseconds(50);
  Duration asymmetry{0};  ///< extra host->rig delay
  double loss_prob = 0.0;
  Duration turnaround = microseconds(40);  ///< rig time between receiving and replying
};

/// A stretch of time in which every one-way delay is multiplied by `factor` (a congested link).
struct DelayBurst {
  Duration start;
  Duration length;
  double factor = 10.0;
};

struct TraceParams {
  sim::OscillatorParams clock;
  LinkParams link;
  double rate_hz = 1.0;
  /// Exchanges per tick, `burst_gap` apart (the host's sync schedule; 1: one per tick).
  int burst = 1;
  Duration burst_gap = milliseconds(5);
  Duration length = seconds(600);
  Duration start = seconds(1);  ///< host time of the first exchange
  std::vector<DelayBurst> bursts;
  std::vector<Duration> resets;  ///< host times at which the rig's counter restarts at zero
  std::uint64_t seed = 1;
};

struct TracePoint {
  SyncExchange exchange;
  /// Ground truth (rig - host) at the exchange's midpoint and at t4, in ns: the estimator never sees it.
  double truth_mid_ns = 0;
  double truth_t4_ns = 0;
  /// Ground truth of the rig's fractional frequency error at the midpoint.
  double truth_rate = 0;
  /// The one-way delays this exchange really had.
  Duration up{0};
  Duration down{0};
};

class ExchangeTrace {
 public:
  explicit ExchangeTrace(TraceParams params);

  [[nodiscard]] const std::vector<TracePoint>& points() const { return points_; }
  [[nodiscard]] const TraceParams& params() const { return params_; }
  /// Ground truth (rig - host) in ns at any host time inside the trace.
  [[nodiscard]] double truth_ns(HostTime t) const;

 private:
  void add_exchange(sim::Rng& rng, HostTime t1);
  [[nodiscard]] double counter_base_ns(HostTime t) const;
  std::int64_t rig_ns(HostTime t) const;

  TraceParams params_;
  mutable sim::Oscillator clock_;
  std::vector<double> reset_base_ns_;  // oscillator reading at each reset: the counter's new zero
  std::vector<TracePoint> points_;
};

}  // namespace timerig::rig
