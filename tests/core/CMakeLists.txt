timerig_add_test_suite(core_tests
  SOURCES
    test_airframe.cpp
    test_bench_errors.cpp
    test_clock_model.cpp
    test_distribution.cpp
    test_event_scheduler.cpp
    test_io_pumps.cpp
    test_latency_histogram.cpp
    test_oscillator.cpp
    test_realtime_stamps.cpp
    test_record.cpp
    test_sim_line.cpp
    test_timestamp.cpp
  LIBS timerig_procedures
  LABELS core)

# Typed time: subtracting stamps of two clock domains must not compile. The control build proves the
# file is otherwise valid, so the failure really is the cross-domain line.
foreach(case control host_minus_rig compare_host_camera host_plus_host)
  set(_expect_fail TRUE)
  if(case STREQUAL "control")
    set(_expect_fail FALSE)
  endif()
  add_test(NAME "compile_fail: ${case}"
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${CMAKE_SOURCE_DIR}
                   -DTIMERIG_CASE_${case} ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail_cross_domain.cpp)
  set_tests_properties("compile_fail: ${case}" PROPERTIES WILL_FAIL ${_expect_fail} LABELS core)
endforeach()

# The benchmark of the simulated world.
add_executable(bench_sim_world ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_sim_world.cpp)
target_link_libraries(bench_sim_world PRIVATE timerig_core)
add_custom_target(run_bench_sim_world COMMAND bench_sim_world DEPENDS bench_sim_world)
add_dependencies(bench run_bench_sim_world)
