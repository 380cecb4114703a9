timerig_add_test_suite(actuator_tests
  SOURCES
    test_commission.cpp
    test_cli_commission.cpp
    test_commission_prompt.cpp
    test_commission_store.cpp
    test_dronecan.cpp
    test_fopdt_fit.cpp
    test_mock_can_bus.cpp
    test_mock_motor.cpp
    test_socketcan_scripted.cpp
  LIBS timerig_commission util
  LABELS actuator)
# The CLI test runs the built binary.
add_dependencies(actuator_tests timerig)

# SocketCAN on a real kernel interface: skipped (77) where the kernel has no CAN or no vcan0.
add_executable(socketcan_live socketcan_live.cpp)
target_link_libraries(socketcan_live PRIVATE timerig_can)
add_test(NAME "socketcan: live vcan0 round trip" COMMAND socketcan_live)
set_tests_properties("socketcan: live vcan0 round trip" PROPERTIES SKIP_RETURN_CODE 77 LABELS actuator)

# Benchmark: the step fit against a 63 % rise-time reading on the same simulated steps.
add_executable(bench_commission_fit ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_commission_fit.cpp)
target_link_libraries(bench_commission_fit PRIVATE timerig_commission)
add_custom_target(run_bench_commission_fit COMMAND bench_commission_fit DEPENDS bench_commission_fit)
add_dependencies(bench run_bench_commission_fit)
