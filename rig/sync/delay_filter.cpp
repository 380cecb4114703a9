#include "rig/sync/delay_filter.hpp"

#include <algorithm>
#include <cmath>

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
  // Rayleigh with scale s: mean s sqrt(pi/2), sd s sqrt(2 - pi/2). The leading-order scale is
  // median / (1.678 sqrt n); the density's curvature and the loss of spiked exchanges push the real
  // gap about 1.5 times higher (measured on exponential-queue traces), hence 1.12.
  const double scale = median_excess_ / (1.12 * std::sqrt(static_cast<double>(ring_.size())));
  gap_ = 1.2533 * scale;
  gap_sd_ = 0.6551 * scale;
}

void DelayFilter::clear() {
  ring_.clear();
  next_ = 0;
  min_ = 0;
  median_excess_ = 0;
  gap_ = 0;
  gap_sd_ = 0;
}

}  // namespace timerig::rig
