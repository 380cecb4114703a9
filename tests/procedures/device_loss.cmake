# A device lost mid-run, across the procedures that use the rig: each must end with a partial,
# aborted record of what it measured before.
timerig_add_test_suite(device_loss_tests
  SOURCES test_rig_unplugged.cpp
  LIBS timerig_proc_clock_sync timerig_pps_procedure timerig_camera_latency timerig_commission
  LABELS "rig;conditions")

add_test(NAME "cli: a rig unplugged mid-run gives partial records, exit 3"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_unplugged.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: a rig unplugged mid-run gives partial records, exit 3" PROPERTIES LABELS "cli;rig" TIMEOUT 300)
