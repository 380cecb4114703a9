#pragma once
// The delay test of the robust estimator (after chrony's): the path's minimum RTT over the recent
// exchanges and the spread of RTTs above it. An exchange whose RTT exceeds the minimum by more than
// `max_dev_ratio` spreads is a spike and is not used. Every exchange enters the window, used or not,
// so a lasting change of the link's base latency is followed once the window has turned over.
//
// The spread is the median excess RTT (robust to the spikes it is there to reject). Since the
// window's minimum is itself only the best of n draws, it lies above the path's true minimum by a
// random gap; `min_gap_ns` is that gap's mean and `min_gap_sd_ns` its spread (for a density that
// rises linearly from the true minimum, as the sum of two queueing delays does, the best of n draws
// is roughly Rayleigh-distributed above it, with a scale proportional to median / sqrt n).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/time/duration.hpp"

namespace timerig::rig {

struct DelayFilterConfig {
  std::size_t window = 256;              ///< exchanges over which the minimum RTT is taken
  double max_dev_ratio = 10.0;           ///< spike when excess RTT > ratio * median excess
  Duration min_gate = microseconds(50);  ///< never reject below this excess (a quiet, fast link)
  std::size_t warmup = 8;                ///< exchanges before the test starts rejecting
};

class DelayFilter {
 public:
  explicit DelayFilter(DelayFilterConfig config = {});

  /// Enters one exchange's RTT into the window.
  void observe(Duration rtt);
  /// Whether an exchange of this RTT passes the delay test against the current window.
  [[nodiscard]] bool accepts(Duration rtt) const { return static_cast<double>(rtt.count() - min_) <= gate_ns(); }
  /// RTT above the path's estimated true minimum (the window's minimum plus the mean gap), in ns.
  [[nodiscard]] double excess_ns(Duration rtt) const {
    return std::max(0.0, static_cast<double>(rtt.count() - min_)) + gap_;
  }

  [[nodiscard]] Duration min_rtt() const { return Duration{min_}; }
  [[nodiscard]] double median_excess_ns() const { return median_excess_; }
  [[nodiscard]] double min_gap_ns() const { return gap_; }
  [[nodiscard]] double min_gap_sd_ns() const { return gap_sd_; }
  /// Largest excess RTT that passes; unbounded during the warm-up.
  [[nodiscard]] double gate_ns() const {
    if (ring_.size() < config_.warmup) {
      return std::numeric_limits<double>::infinity();
    }
    return std::max(config_.max_dev_ratio * median_excess_, static_cast<double>(config_.min_gate.count()));
  }
  [[nodiscard]] std::size_t count() const { return ring_.size(); }
  void clear();

 private:
  DelayFilterConfig config_;
  std::vector<std::int64_t> ring_;
  std::size_t next_ = 0;
  std::int64_t min_ = 0;
  double median_excess_ = 0;
  double gap_ = 0;
  double gap_sd_ = 0;
  std::vector<std::int64_t> scratch_;
};

}  // namespace timerig::rig
