#include "tests/coverage/coverage_case.hpp"

namespace timerig::coverage {

// Each case's run function, in its own file.
void run_clock_sync_case(std::uint64_t seed, Tally& tally);
void run_pps_case(std::uint64_t seed, Tally& tally);
void run_qemu_traces_case(std::uint64_t seed, Tally& tally);

const std::vector<CoverageCase>& coverage_cases() {
  // One line per case: {name, run, seeds in ctest}.
  static const std::vector<CoverageCase> cases{
      {"clock_sync", run_clock_sync_case, 6},
      {"pps", run_pps_case, 4},
      {"clock_sync/qemu_traces", run_qemu_traces_case, 6},
  };
  return cases;
}

}  // namespace timerig::coverage
