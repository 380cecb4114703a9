timerig_add_test_suite(can_tests
  SOURCES
    test_dronecan.cpp
    test_mock_can_bus.cpp
    test_mock_motor.cpp
    test_socketcan_scripted.cpp
  LIBS timerig_commission
  LABELS actuator)

# SocketCAN on a real kernel interface: skipped (77) where the kernel has no CAN or no vcan0.
add_executable(socketcan_live socketcan_live.cpp)
target_link_libraries(socketcan_live PRIVATE timerig_can)
add_test(NAME "socketcan: live vcan0 round trip" COMMAND socketcan_live)
set_tests_properties("socketcan: live vcan0 round trip" PROPERTIES SKIP_RETURN_CODE 77 LABELS actuator)
