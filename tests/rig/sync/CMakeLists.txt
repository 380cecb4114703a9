timerig_add_test_suite(sync_tests
  SOURCES
    test_baselines.cpp
    test_burst_selector.cpp
    test_delay_filter.cpp
    test_error_bound.cpp
    test_exchange_csv.cpp
    test_exchange_trace.cpp
    test_make_estimator.cpp
    test_robust_estimator.cpp
  LIBS timerig_rig_sync
  LABELS sync)

# Robust estimator against the two baselines on the same traces: p99 error ratios and add() cost.
add_executable(bench_clock_sync ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_clock_sync.cpp)
target_link_libraries(bench_clock_sync PRIVATE timerig_rig_sync)
add_custom_target(run_bench_clock_sync COMMAND bench_clock_sync DEPENDS bench_clock_sync)
add_dependencies(bench run_bench_clock_sync)
