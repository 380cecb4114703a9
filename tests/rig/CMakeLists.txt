timerig_add_test_suite(rig_protocol_tests
  SOURCES test_protocol.cpp
  LIBS timerig_rig_protocol
  LABELS rig)

# The shared protocol headers must compile for the MCU: freestanding, no exceptions, no RTTI.
find_program(ARM_NONE_EABI_GXX arm-none-eabi-g++)
if(ARM_NONE_EABI_GXX)
  add_test(NAME "rig_protocol: freestanding arm-none-eabi build"
           COMMAND ${ARM_NONE_EABI_GXX} -std=c++20 -ffreestanding -fno-exceptions -fno-rtti -mcpu=cortex-m4 -mthumb
                   -Wall -Wextra -Werror -Wpedantic -Wshadow -Wnon-virtual-dtor -I${PROJECT_SOURCE_DIR}
                   -c ${CMAKE_CURRENT_SOURCE_DIR}/freestanding_check.cpp -o ${CMAKE_CURRENT_BINARY_DIR}/freestanding_check.o)
  include(${PROJECT_SOURCE_DIR}/rig/firmware/core/sources.cmake)
  foreach(src ${TIMERIG_FIRMWARE_CORE_SOURCES})
    get_filename_component(_name ${src} NAME_WE)
    add_test(NAME "rig_firmware_core: freestanding arm-none-eabi build of ${_name}"
             COMMAND ${ARM_NONE_EABI_GXX} -std=c++20 -ffreestanding -fno-exceptions -fno-rtti -mcpu=cortex-m4 -mthumb
                     -Os -Wall -Wextra -Werror -Wpedantic -Wshadow -Wnon-virtual-dtor -I${PROJECT_SOURCE_DIR}
                     -c ${src} -o ${CMAKE_CURRENT_BINARY_DIR}/${_name}.arm.o)
    set_tests_properties("rig_firmware_core: freestanding arm-none-eabi build of ${_name}" PROPERTIES LABELS rig)
  endforeach()
  set_tests_properties("rig_protocol: freestanding arm-none-eabi build" PROPERTIES LABELS rig)
else()
  add_test(NAME "rig_protocol: freestanding arm-none-eabi build"
           COMMAND sh -c "echo 'skipped: arm-none-eabi-g++ not installed'; exit 77")
  set_tests_properties("rig_protocol: freestanding arm-none-eabi build" PROPERTIES SKIP_RETURN_CODE 77 LABELS rig)
endif()

timerig_add_test_suite(rig_firmware_core_tests
  SOURCES test_firmware_core.cpp
  LIBS timerig_rig_firmware_core
  LABELS rig)

timerig_add_test_suite(rig_host_tests
  SOURCES test_sim_rig.cpp test_rig_pulse_output.cpp test_rig_edge_source.cpp
  LIBS timerig_rig_host
  LABELS rig)

# End-to-end clock sync on the sim rig, and the `timerig sync` CLI (needs the timerig binary).
timerig_add_test_suite(rig_sync_e2e_tests
  SOURCES test_sync_e2e.cpp
  LIBS timerig_proc_clock_sync
  LABELS rig)
add_dependencies(rig_sync_e2e_tests timerig)
