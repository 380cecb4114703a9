timerig_add_test_suite(actuator_tests
  SOURCES
    test_commission.cpp
    test_cli_commission.cpp
    test_commission_prompt.cpp
    test_commission_store.cpp
    test_commission_timing.cpp
    test_fopdt_fit.cpp
  LIBS timerig_commission timerig_can_mock util
  LABELS actuator)
# The CLI test runs the built binary.
add_dependencies(actuator_tests timerig)

# Benchmark: the step fit against a 63 % rise-time reading on the same simulated steps.
add_executable(bench_commission_fit ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_commission_fit.cpp)
target_link_libraries(bench_commission_fit PRIVATE timerig_commission)
add_custom_target(run_bench_commission_fit COMMAND bench_commission_fit DEPENDS bench_commission_fit)
add_dependencies(bench run_bench_commission_fit)
