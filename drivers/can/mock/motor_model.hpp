#pragma once
// Ground truth of a simulated motor: first-order speed dynamics with separate time constants for
// speeding up and slowing down, toward a target saturated at rpm_max. Between target changes the
// speed and the shaft angle have closed forms, so the model is exact at any instant:
//
//   rpm(t)  = T + (w0 - T) * exp(-(t - t0) / tau)
//   revs(t) = revs0 + (T * (t - t0) + (w0 - T) * tau * (1 - exp(-(t - t0) / tau))) / 60
//
// with tau = tau_up when T > w0 else tau_down. Dead time is the caller's: a command takes effect
// as a new target `dead_time` after it arrived.

#include <optional>

#include "core/time/timestamp.hpp"

namespace timerig::can::mock {

struct MotorDynamics {
  Duration tau_up{};
  Duration tau_down{};
  double rpm_max = 0;
};

class MotorModel {
 public:
  explicit MotorModel(MotorDynamics dynamics) : dyn_(dynamics) {}

  /// From `t` on, the speed heads for `rpm` (saturated to 0..rpm_max). `t` must not go backwards.
  void set_target(SimTime t, double rpm);
  [[nodiscard]] double rpm_at(SimTime t) const;
  [[nodiscard]] double revolutions_at(SimTime t) const;
  /// When the shaft reaches `revs` revolutions if the target does not change again; nothing if it
  /// never does (the motor is stopping short of it).
  [[nodiscard]] std::optional<SimTime> time_of_revolutions(double revs) const;
  [[nodiscard]] double target() const { return target_; }
  [[nodiscard]] const MotorDynamics& dynamics() const { return dyn_; }

 private:
  [[nodiscard]] double tau_s() const;
  MotorDynamics dyn_;
  SimTime t0_{};
  double rpm0_ = 0;
  double revs0_ = 0;
  double target_ = 0;
};

}  // namespace timerig::can::mock
