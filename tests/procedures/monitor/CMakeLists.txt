timerig_add_test_suite(monitor_tests
  SOURCES test_health_monitor.cpp test_metrics_exporter.cpp
  LIBS timerig_monitor timerig_live_adapters timerig_monitor_metrics timerig_pipeline_mock PkgConfig::HTTPLIB
  LABELS monitor)

# `timerig monitor` on a mocked bench whose publisher stalls: 1 Hz JSON lines, a staleness alarm
# during the stall and none after, exit 1 because an alarm was raised.
add_test(NAME "cli: monitor"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_monitor.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: monitor" PROPERTIES LABELS "monitor;cli" TIMEOUT 120)

# The rig-sync adapter on simulated rigs: quiet, reset mid-run, RTT spike burst.
add_test(NAME "cli: monitor rig-sync alarms on a rig reset and a spike burst, not on a quiet rig"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_monitor_sync.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: monitor rig-sync alarms on a rig reset and a spike burst, not on a quiet rig"
                     PROPERTIES LABELS "monitor;cli" TIMEOUT 120)

# The camera adapter on a real bench: Aravis's in-process fake camera, real host clock, 4 s each.
add_test(NAME "cli: monitor and pipeline-latency on the Aravis fake camera"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_live_aravis.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: monitor and pipeline-latency on the Aravis fake camera"
                     PROPERTIES LABELS "monitor;cli;aravis" TIMEOUT 60)

# The rig-sync adapter on the real firmware under QEMU; skipped (77) without QEMU or the image.
find_program(TIMERIG_QEMU_SYSTEM_ARM qemu-system-arm)
if(TIMERIG_FIRMWARE AND TIMERIG_FIRMWARE_BUILT AND TIMERIG_QEMU_SYSTEM_ARM)
  add_test(NAME "cli: monitor on the QEMU rig"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_monitor_qemu.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR}
                   ${TIMERIG_FIRMWARE_DIR}/timerig_fw_qemu.elf)
  set_tests_properties("cli: monitor on the QEMU rig" PROPERTIES LABELS "monitor;qemu" TIMEOUT 60 RUN_SERIAL TRUE
                       SKIP_RETURN_CODE 77)
else()
  if(NOT TIMERIG_FIRMWARE)
    set(_monitor_qemu_skip "configured with -DTIMERIG_FIRMWARE=OFF")
  elseif(NOT TIMERIG_FIRMWARE_BUILT)
    set(_monitor_qemu_skip "arm-none-eabi-gcc not installed (Debian gcc-arm-none-eabi), no firmware image")
  else()
    set(_monitor_qemu_skip "qemu-system-arm not installed (Debian qemu-system-arm)")
  endif()
  add_test(NAME "cli: monitor on the QEMU rig" COMMAND sh -c "echo 'skipped: ${_monitor_qemu_skip}'; exit 77")
  set_tests_properties("cli: monitor on the QEMU rig" PROPERTIES SKIP_RETURN_CODE 77 LABELS "monitor;qemu")
endif()

# `monitor --metrics` scraped by a real Prometheus server on loopback; skipped (77) without it.
add_test(NAME "cli: monitor --metrics is scraped by Prometheus and passes promtool"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_monitor_prometheus.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: monitor --metrics is scraped by Prometheus and passes promtool"
                     PROPERTIES LABELS "monitor;cli" TIMEOUT 120 SKIP_RETURN_CODE 77)
