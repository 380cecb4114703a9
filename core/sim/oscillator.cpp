#include "core/sim/oscillator.hpp"

#include <cmath>

namespace timerig::sim {

Oscillator::Oscillator(OscillatorParams params, Rng rng, Duration step)
    : params_(params), rng_(std::move(rng)), step_(step) {}

void Oscillator::extend_to(std::size_t segment) {
  const double sigma = params_.random_walk_ppm * 1e-6 * std::sqrt(to_seconds(step_));
  while (freq_.size() <= segment) {
    const double previous = freq_.empty() ? 0.0 : freq_.back();
    const double f = previous + rng_.normal(0.0, sigma);
    freq_.push_back(f);
    wander_at_.push_back(wander_at_.back() + f * static_cast<double>(step_.count()));
  }
}

double Oscillator::wander_ns(SimTime t) {
  if (params_.random_walk_ppm <= 0.0 || t.ns() <= 0) {
    return 0.0;
  }
  const auto k = static_cast<std::size_t>(t.ns() / step_.count());
  extend_to(k);
  const double into = static_cast<double>(t.ns() - static_cast<std::int64_t>(k) * step_.count());
  return wander_at_[k] + freq_[k] * into;
}

double Oscillator::offset_ns_at(SimTime t) {
  return params_.offset_s * 1e9 + params_.drift_ppm * 1e-6 * static_cast<double>(t.ns()) + wander_ns(t);
}

std::int64_t Oscillator::local_ns(SimTime t) { return t.ns() + std::llround(offset_ns_at(t)); }

double Oscillator::rate_at(SimTime t) {
  double f = params_.drift_ppm * 1e-6;
  if (params_.random_walk_ppm > 0.0 && t.ns() > 0) {
    const auto k = static_cast<std::size_t>(t.ns() / step_.count());
    extend_to(k);
    f += freq_[k];
  }
  return f;
}

SimTime Oscillator::true_time(std::int64_t local) {
  // local(t) has slope 1 + O(1e-4): fixed-point iteration on t = local - offset(t) converges by a
  // factor of the rate error per step; a few steps reach the nanosecond.
  std::int64_t t = local - std::llround(params_.offset_s * 1e9);
  for (int i = 0; i < 6; ++i) {
    const std::int64_t next = local - std::llround(offset_ns_at(SimTime::from_ns(t)));
    if (next == t) {
      break;
    }
    t = next;
  }
  return SimTime::from_ns(t);
}

}  // namespace timerig::sim
