#include "procedures/commission/step_plan.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace timerig::procedures::commission {

using config::Range;

std::vector<double> StepPlan::levels() const {
  std::vector<double> out;
  for (const double op : operating_points) {
    out.push_back(op);
    for (int r = 0; r < repeats; ++r) {
      out.push_back(op + step);
      out.push_back(op);
    }
  }
  return out;
}

StepPlan load_step_plan(const config::Airframe& airframe) {
  const auto& lim = airframe.limits();
  StepPlan plan;
  const auto node = airframe.root().optional_child("steps");
  if (node) {
    node->expect_keys({"operating_points", "step", "repeats", "hold_ms", "settle_ms", "min_response_rpm"});
    plan.step = node->number_or("step", plan.step, Range{0.0, 1.0, true, false});
    plan.repeats = static_cast<int>(node->integer_or("repeats", plan.repeats, Range::between(1, 50)));
    plan.hold = from_milliseconds(node->number_or("hold_ms", 1000, Range::between(50, 60000)));
    plan.settle = from_milliseconds(node->number_or("settle_ms", 1500, Range::between(50, 60000)));
    plan.min_response_rpm = node->number_or("min_response_rpm", plan.min_response_rpm, Range::positive());
  }
  if (node && node->has("operating_points")) {
    plan.operating_points = node->numbers("operating_points", Range::probability());
    if (plan.operating_points.empty()) {
      node->fail("operating_points", "at least one throttle level");
    }
    for (const double op : plan.operating_points) {
      if (op < lim.throttle_min || op + plan.step > lim.throttle_max) {
        node->fail("operating_points",
                   fmt::format("levels with level and level + step ({}) inside the airframe's throttle limits [{}, {}]",
                               plan.step, lim.throttle_min, lim.throttle_max));
      }
    }
  } else {
    // Three points spread over what the limits allow.
    const double lo = std::max(lim.throttle_min, 0.1);
    const double hi = lim.throttle_max - plan.step;
    if (hi < lo) {
      const auto& where = node ? *node : airframe.root();
      where.fail("step", fmt::format("a step that fits between throttle_min {} and throttle_max {}", lim.throttle_min,
                                     lim.throttle_max));
    }
    plan.operating_points = {lo, 0.5 * (lo + hi), hi};
  }
  return plan;
}

}  // namespace timerig::procedures::commission
