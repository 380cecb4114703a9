#include "rig/sync/delay_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace timerig::rig {

DelayFilter::DelayFilter(DelayFilterConfig config) : config_(config) {
  ring_.reserve(config_.window);
  scratch_.reserve(config_.window);
}

void DelayFilter::observe(Duration rtt) {
  if (ring_.size() < config_.window) {
    ring_.push_back(rtt.count());
  } else {
    ring_[next_] = rtt.count();
    next_ = (next_ + 1) % config_.window;
  }
  min_ = *std::min_element(ring_.begin(), ring_.end());
  scratch_.assign(ring_.begin(), ring_.end());
  const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 2);
  std::nth_element(scratch_.begin(), mid, scratch_.end());
  median_excess_ = static_cast<double>(*mid - min_);
  // The best of n draws near a density that rises linearly from the path's minimum (two summed
  // queueing delays) lies about 0.75 median / sqrt(n) above it.
  gap_ = 0.75 * median_excess_ / std::sqrt(static_cast<double>(ring_.size()));
}

double DelayFilter::gate_ns() const {
  if (ring_.size() < config_.warmup) {
    return std::numeric_limits<double>::infinity();
  }
  return std::max(config_.max_dev_ratio * median_excess_, static_cast<double>(config_.min_gate.count()));
}

bool DelayFilter::accepts(Duration rtt) const { return static_cast<double>(rtt.count() - min_) <= gate_ns(); }

double DelayFilter::excess_ns(Duration rtt) const {
  return std::max(0.0, static_cast<double>(rtt.count() - min_)) + gap_;
}

void DelayFilter::clear() {
  ring_.clear();
  next_ = 0;
  min_ = 0;
  median_excess_ = 0;
  gap_ = 0;
}

}  // namespace timerig::rig
