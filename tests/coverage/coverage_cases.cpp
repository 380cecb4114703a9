#include "tests/coverage/coverage_case.hpp"

#include "tests/coverage/case_camera_latency.hpp"
#include "tests/coverage/case_commission.hpp"
#include "tests/coverage/case_trigger_sync.hpp"

namespace timerig::coverage {

// Each case's run function, in its own file.
void run_clock_sync_case(std::uint64_t seed, Tally& tally);
void run_pps_case(std::uint64_t seed, Tally& tally);
void run_qemu_traces_case(std::uint64_t seed, Tally& tally);

const std::vector<CoverageCase>& coverage_cases() {
  // One line per case: {name, run, seeds in ctest}.
  static const std::vector<CoverageCase> cases{
      {"camera_latency/mock_led", camera_latency_mock_led_case, 4},
      {"camera_latency/rig_led", camera_latency_rig_led_case, 4},
      {"trigger_sync", trigger_sync_case, 6},
      {"commission/tachometer", commission_tachometer_case, 2},
      {"commission/telemetry_unknown_delay", commission_telemetry_unknown_delay_case, 2},
      {"commission/telemetry_declared_delay", commission_telemetry_declared_delay_case, 2},
      {"commission/telemetry_stored_delay", commission_telemetry_stored_delay_case, 1},
      {"clock_sync", run_clock_sync_case, 6},
      {"pps", run_pps_case, 4},
      {"clock_sync/qemu_traces", run_qemu_traces_case, 6},
  };
  return cases;
}

}  // namespace timerig::coverage
