#pragma once
// Baseline (b): PX4's Timesync filter (src/lib/timesync), rebuilt for this interface.
//
// A double-exponential (Holt) smoother of the offset samples: level and per-sample trend, with both
// gains scheduled from 0.05 to 0.003 along a sigmoid over the first 500 accepted samples. Samples with
// an RTT of 10 ms or more are dropped. Once converged (500 accepted samples, nothing else), a sample
// more than 100 ms from the estimate is dropped and counted; the sixth such sample in a row (more
// than five) resets the filter, as a time jump of the remote clock. PX4 measures RTT including the
// remote's turnaround and holds the offset between samples; here RTT is the link's (turnaround
// removed) and the trend is extrapolated between samples, both slightly in the filter's favour.
// PX4 publishes no uncertainty: the one given here is the smoothed RMS innovation.

#include <cstddef>
#include <cstdint>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

struct Px4Config {
  double gain_initial = 0.05;
  double gain_final = 0.003;
  std::size_t convergence_window = 500;
  Duration max_rtt = milliseconds(10);
  Duration max_deviation = milliseconds(100);
  int max_consecutive_high_deviation = 5;
};

class Px4Estimator final : public ClockSyncEstimator {
 public:
  explicit Px4Estimator(Px4Config config = {}) : config_(config) {}

  [[nodiscard]] std::string_view name() const override { return "px4"; }
  bool add(const SyncExchange& exchange) override;
  [[nodiscard]] SyncEstimate estimate(HostTime at) const override;
  void reset() override;

  /// Accepted samples since the last reset (PX4's `_sequence`).
  [[nodiscard]] std::size_t sequence() const { return sequence_; }
  /// Filter resets triggered by consecutive high deviations since construction.
  [[nodiscard]] std::size_t jump_resets() const { return jump_resets_; }

 private:
  [[nodiscard]] bool converged() const { return sequence_ >= config_.convergence_window; }
  void reset_filter();

  Px4Config config_;
  std::size_t sequence_ = 0;
  double offset_ns_ = 0;
  double skew_ns_ = 0;  // trend per accepted sample
  double alpha_ = 0.05;
  double beta_ = 0.05;
  int high_deviation_count_ = 0;
  std::size_t jump_resets_ = 0;
  // Extrapolation of the trend between samples needs the time of the last one and their spacing.
  HostTime last_mid_{};
  double mean_interval_ns_ = 0;
  double innovation_var_ = 0;
};

}  // namespace timerig::rig
