#include "rig/sync/lowpass_estimator.hpp"

#include <cmath>

#include "rig/sync/offset_sample.hpp"

namespace timerig::rig {

bool LowPassEstimator::add(const SyncExchange& exchange) {
  const auto sample = static_cast<double>(offset_sample_ns(exchange));
  if (count_ == 0) {
    offset_ns_ = sample;
  } else {
    const double innovation = sample - offset_ns_;
    offset_ns_ += config_.gain * innovation;
    innovation_var_ += config_.gain * (innovation * innovation - innovation_var_);
  }
  ++count_;
  return true;
}

SyncEstimate LowPassEstimator::estimate(HostTime at) const {
  SyncEstimate e;
  e.empty = count_ == 0;
  if (e.empty) {
    return e;
  }
  // The innovations' spread is the spread of the samples, not of their mean: scale it by the
  // filter's noise bandwidth sqrt(gain / (2 - gain)).
  const double sigma = std::sqrt(innovation_var_ * config_.gain / (2.0 - config_.gain));
  e.uncertainty = Duration{static_cast<std::int64_t>(std::llround(sigma))};
  e.model = model_at(at, offset_ns_, 0.0, e.uncertainty, 0.0);
  e.converged = count_ >= config_.converge_samples;
  e.samples_used = count_;
  return e;
}

void LowPassEstimator::reset() { *this = LowPassEstimator(config_); }

}  // namespace timerig::rig
