timerig_add_test_suite(monitor_tests
  SOURCES test_health_monitor.cpp
  LIBS timerig_monitor
  LABELS monitor)

# `timerig monitor` on a mocked bench whose publisher stalls: 1 Hz JSON lines, a staleness alarm
# during the stall and none after, exit 1 because an alarm was raised.
add_test(NAME "cli: monitor"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_monitor.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: monitor" PROPERTIES LABELS "monitor;cli" TIMEOUT 120)
