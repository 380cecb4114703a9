#include "drivers/can/mock/motor_model.hpp"

#include <algorithm>
#include <cmath>

namespace timerig::can::mock {

double MotorModel::tau_s() const { return to_seconds(target_ > rpm0_ ? dyn_.tau_up : dyn_.tau_down); }

void MotorModel::set_target(SimTime t, double rpm) {
  const double w = rpm_at(t);
  revs0_ = revolutions_at(t);
  rpm0_ = w;
  t0_ = t;
  target_ = std::clamp(rpm, 0.0, dyn_.rpm_max);
}

double MotorModel::rpm_at(SimTime t) const {
  const double dt = std::max(0.0, to_seconds(t - t0_));
  return target_ + (rpm0_ - target_) * std::exp(-dt / tau_s());
}

double MotorModel::revolutions_at(SimTime t) const {
  const double dt = std::max(0.0, to_seconds(t - t0_));
  const double tau = tau_s();
  return revs0_ + (target_ * dt + (rpm0_ - target_) * tau * (1.0 - std::exp(-dt / tau))) / 60.0;
}

std::optional<SimTime> MotorModel::time_of_revolutions(double revs) const {
  if (revs <= revs0_) {
    return t0_;
  }
  const double tau = tau_s();
  if (target_ <= 0.0 && revs >= revs0_ + rpm0_ * tau / 60.0 - 1e-12) {
    return std::nullopt;  // coasting to a stop before reaching it
  }
  // Bracket, then bisect with Newton steps: revolutions are monotonic in time while rpm >= 0.
  double lo = 0.0;
  double hi = 1e-3;
  while (revolutions_at(t0_ + from_seconds(hi)) < revs) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e6) {
      return std::nullopt;
    }
  }
  double x = 0.5 * (lo + hi);
  for (int i = 0; i < 200; ++i) {
    const SimTime tx = t0_ + from_seconds(x);
    const double f = revolutions_at(tx) - revs;
    if (std::abs(f) < 1e-9 || hi - lo < 1e-10) {
      break;
    }
    (f > 0 ? hi : lo) = x;
    const double slope = rpm_at(tx) / 60.0;
    const double newton = slope > 0 ? x - f / slope : lo;
    x = (newton > lo && newton < hi) ? newton : 0.5 * (lo + hi);
  }
  return t0_ + from_seconds(x);
}

}  // namespace timerig::can::mock
