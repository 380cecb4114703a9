#pragma once
// `timerig commission` as a step of `timerig demo`.

#include "cli/demo_steps.hpp"

namespace timerig::cli {

DemoStepResult commission_demo_step(const DemoOptions& options);

}  // namespace timerig::cli
