#include "tests/coverage/coverage_case.hpp"

namespace timerig::coverage {

const std::vector<CoverageCase>& coverage_cases() {
  // One line per case: {name, run, seeds in ctest}.
  static const std::vector<CoverageCase> cases{};
  return cases;
}

}  // namespace timerig::coverage
