#pragma once
// The throttle levels a motor is commissioned through, from the airframe's optional `steps:`:
//
//   steps: {operating_points: [0.2, 0.35, 0.5], step: 0.1, repeats: 2, hold_ms: 1000,
//           settle_ms: 1500, min_response_rpm: 200}
//
// At each operating point the throttle steps up by `step` and back, `repeats` times; every change
// after the first spin-up is a step the fit uses. Every level must lie inside the airframe's
// throttle limits, or the file is rejected at the offending key.

#include <vector>

#include "core/config/airframe.hpp"
#include "core/time/duration.hpp"

namespace timerig::procedures::commission {

struct StepPlan {
  std::vector<double> operating_points;
  double step = 0.1;
  int repeats = 2;
  Duration hold = milliseconds(1000);
  Duration settle = milliseconds(1500);
  double min_response_rpm = 200;

  /// The sequence of throttle levels: the spin-up level first, then one level per step.
  [[nodiscard]] std::vector<double> levels() const;
};

StepPlan load_step_plan(const config::Airframe& airframe);

}  // namespace timerig::procedures::commission
