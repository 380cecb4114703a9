#include "tests/coverage/coverage_case.hpp"

#include "tests/coverage/case_camera_latency.hpp"

namespace timerig::coverage {

const std::vector<CoverageCase>& coverage_cases() {
  // One line per case: {name, run, seeds in ctest}.
  static const std::vector<CoverageCase> cases{
      {"camera_latency/mock_led", camera_latency_mock_led_case, 4},
      {"camera_latency/rig_led", camera_latency_rig_led_case, 4},
  };
  return cases;
}

}  // namespace timerig::coverage
