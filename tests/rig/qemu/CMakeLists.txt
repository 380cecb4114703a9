# The STM32F4 firmware under QEMU: the real QEMU image driven over its serial link and qtest, and
# the on-target self-test whose exit code comes back through semihosting. QEMU runs are serialised
# and run alone (RUN_SERIAL): their timing checks need the host's cores, which the machine has two of.
find_program(TIMERIG_QEMU_SYSTEM_ARM qemu-system-arm)
set(_skip_reason "")
if(NOT TIMERIG_FIRMWARE)
  set(_skip_reason "configured with -DTIMERIG_FIRMWARE=OFF")
elseif(NOT TIMERIG_FIRMWARE_BUILT)
  set(_skip_reason "arm-none-eabi-gcc not installed (Debian gcc-arm-none-eabi), no firmware image")
elseif(NOT TIMERIG_QEMU_SYSTEM_ARM)
  set(_skip_reason "qemu-system-arm not installed (Debian qemu-system-arm)")
endif()

if(_skip_reason STREQUAL "")
  timerig_add_test_suite(qemu_firmware_tests
    SOURCES test_qemu_firmware.cpp test_qemu_machine.cpp test_qemu_rig_edges.cpp test_qemu_trigger_sync.cpp
            test_qemu_lossy_commands.cpp
    LIBS timerig_rig_qemu timerig_rig_qemu_driver timerig_rig_sync timerig_trigger_sync
    LABELS qemu
    PROPERTIES RUN_SERIAL TRUE TIMEOUT 30)
  string(REPLACE "." ";" _v ${PROJECT_VERSION})
  list(GET _v 0 _major)
  list(GET _v 1 _minor)
  target_compile_definitions(qemu_firmware_tests PRIVATE
    TIMERIG_QEMU_FIRMWARE="${TIMERIG_FIRMWARE_DIR}/timerig_fw_qemu.elf"
    TIMERIG_QEMU_FIRMWARE_SLOW_LINK="${TIMERIG_FIRMWARE_DIR}/timerig_fw_qemu_19200.elf"
    TIMERIG_FW_MAJOR=${_major} TIMERIG_FW_MINOR=${_minor})
  add_dependencies(qemu_firmware_tests timerig_firmware_stm32f4)

  add_test(NAME "firmware: on-target self-test under QEMU (semihosting exit code)"
           COMMAND ${TIMERIG_QEMU_SYSTEM_ARM} -M netduinoplus2 -nodefaults -display none
                   -semihosting-config enable=on,target=native -kernel ${TIMERIG_FIRMWARE_DIR}/timerig_fw_selftest.elf)
  set_tests_properties("firmware: on-target self-test under QEMU (semihosting exit code)"
                       PROPERTIES TIMEOUT 30 RUN_SERIAL TRUE LABELS qemu)
else()
  add_test(NAME "qemu_firmware: skipped" COMMAND sh -c "echo 'skipped: ${_skip_reason}'; exit 77")
  set_tests_properties("qemu_firmware: skipped" PROPERTIES SKIP_RETURN_CODE 77 LABELS qemu)
endif()
