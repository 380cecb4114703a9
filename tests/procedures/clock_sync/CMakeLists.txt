# End-to-end clock sync on the sim rig, and the `timerig sync` CLI (needs the timerig binary).
timerig_add_test_suite(rig_sync_e2e_tests
  SOURCES test_sync_e2e.cpp
  LIBS timerig_proc_clock_sync
  LABELS rig)
add_dependencies(rig_sync_e2e_tests timerig)

# Ctrl-C during `timerig sync` on the firmware under QEMU: partial record, reason interrupted, exit
# 130. Skipped (77) without QEMU or the firmware image.
find_program(TIMERIG_QEMU_SYSTEM_ARM qemu-system-arm)
if(TIMERIG_FIRMWARE AND TIMERIG_FIRMWARE_BUILT AND TIMERIG_QEMU_SYSTEM_ARM)
  add_test(NAME "cli: sync on the QEMU rig interrupted by SIGINT exits 130 with a partial record"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_sync_interrupted.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR}
                   ${TIMERIG_FIRMWARE_DIR}/timerig_fw_qemu.elf)
  set_tests_properties("cli: sync on the QEMU rig interrupted by SIGINT exits 130 with a partial record"
                       PROPERTIES LABELS "cli;qemu" TIMEOUT 90 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
else()
  add_test(NAME "cli: sync on the QEMU rig interrupted by SIGINT exits 130 with a partial record"
           COMMAND sh -c "echo 'skipped: no QEMU or no firmware image (qemu-system-arm, gcc-arm-none-eabi)'; exit 77")
  set_tests_properties("cli: sync on the QEMU rig interrupted by SIGINT exits 130 with a partial record"
                       PROPERTIES SKIP_RETURN_CODE 77 LABELS "cli;qemu")
endif()
