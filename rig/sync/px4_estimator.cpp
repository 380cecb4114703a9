#include "rig/sync/px4_estimator.hpp"

#include <cmath>

#include "rig/sync/offset_sample.hpp"

namespace timerig::rig {

bool Px4Estimator::add(const SyncExchange& exchange) {
  const auto sample = static_cast<double>(offset_sample_ns(exchange));
  if (exchange.rtt() >= config_.max_rtt) {
    return false;
  }
  const double deviation = std::abs(offset_ns_ - sample);
  if (converged() && deviation > static_cast<double>(config_.max_deviation.count())) {
    if (++high_deviation_count_ > config_.max_consecutive_high_deviation) {
      reset_filter();
      ++jump_resets_;
    }
    return false;
  }

  if (!converged()) {
    // PX4's gain schedule: a sigmoid from the initial to the final gain over the window.
    const double progress = static_cast<double>(sequence_) / static_cast<double>(config_.convergence_window);
    const double p = 1.0 - std::exp(0.5 * (1.0 - 1.0 / (1.0 - progress)));
    alpha_ = p * config_.gain_final + (1.0 - p) * config_.gain_initial;
    beta_ = alpha_;
  } else {
    alpha_ = beta_ = config_.gain_final;
  }

  const HostTime mid = exchange.midpoint();
  if (sequence_ == 0) {
    offset_ns_ = sample;
  } else {
    const double previous = offset_ns_;
    const double predicted = offset_ns_ + skew_ns_;
    innovation_var_ += alpha_ * ((sample - predicted) * (sample - predicted) - innovation_var_);
    offset_ns_ = alpha_ * sample + (1.0 - alpha_) * predicted;
    skew_ns_ = beta_ * (offset_ns_ - previous) + (1.0 - beta_) * skew_ns_;
    const auto interval = static_cast<double>((mid - last_mid_).count());
    mean_interval_ns_ = sequence_ == 1 ? interval : mean_interval_ns_ + 0.05 * (interval - mean_interval_ns_);
  }
  last_mid_ = mid;
  ++sequence_;
  high_deviation_count_ = 0;
  return true;
}

SyncEstimate Px4Estimator::estimate(HostTime at) const {
  SyncEstimate e;
  e.empty = sequence_ == 0;
  if (e.empty) {
    return e;
  }
  const double rate = mean_interval_ns_ > 0 ? skew_ns_ / mean_interval_ns_ : 0.0;
  const double offset = offset_ns_ + rate * static_cast<double>((at - last_mid_).count());
  e.uncertainty = Duration{static_cast<std::int64_t>(std::llround(std::sqrt(innovation_var_)))};
  e.model = model_at(at, offset, rate, e.uncertainty, 0.0);
  e.converged = converged();
  e.samples_used = sequence_;
  return e;
}

void Px4Estimator::reset_filter() {
  sequence_ = 0;
  offset_ns_ = 0;
  skew_ns_ = 0;
  alpha_ = beta_ = config_.gain_initial;
  high_deviation_count_ = 0;
  mean_interval_ns_ = 0;
  innovation_var_ = 0;
}

void Px4Estimator::reset() {
  reset_filter();
  jump_resets_ = 0;
}

}  // namespace timerig::rig
