# Coverage of published uncertainties against the simulator's truth. The tally's own tests, and
# every case of coverage_cases.cpp over a few seeds (test_coverage_cases.cpp, in the suite once a
# case exists); `bench_coverage` (bench target) over many.
set(_coverage_case_sources coverage_cases.cpp)
set(_coverage_case_libs timerig_procedures)
# Clock sync and PPS.
list(APPEND _coverage_case_sources case_clock_sync.cpp case_pps.cpp case_qemu_traces.cpp)
list(APPEND _coverage_case_libs timerig_proc_clock_sync timerig_pps_procedure)
# Camera latency, trigger sync, commissioning.
list(APPEND _coverage_case_sources case_camera_latency.cpp case_trigger_sync.cpp case_commission.cpp)
list(APPEND _coverage_case_libs timerig_camera_latency timerig_trigger_sync timerig_commission timerig_camera_mock)

timerig_add_test_suite(coverage_tests
  SOURCES
    test_coverage_tally.cpp
    test_coverage_cases.cpp
    ${_coverage_case_sources}
  LIBS ${_coverage_case_libs}
  LABELS coverage)

add_executable(bench_coverage bench_coverage.cpp ${_coverage_case_sources})
target_link_libraries(bench_coverage PRIVATE ${_coverage_case_libs})
# The cases read fixtures and recorded traces from the source tree, as the suites do.
target_compile_definitions(bench_coverage PRIVATE TIMERIG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                  TIMERIG_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_custom_target(run_bench_coverage COMMAND bench_coverage DEPENDS bench_coverage)
add_dependencies(bench run_bench_coverage)
