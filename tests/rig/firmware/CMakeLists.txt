timerig_add_test_suite(rig_firmware_core_tests
  SOURCES test_firmware_core.cpp
  LIBS timerig_rig_firmware_core
  LABELS rig)

# The firmware core must compile for the MCU: freestanding, no exceptions, no RTTI.
find_program(ARM_NONE_EABI_GXX arm-none-eabi-g++)
if(ARM_NONE_EABI_GXX)
  include(${PROJECT_SOURCE_DIR}/rig/firmware/core/sources.cmake)
  foreach(src ${TIMERIG_FIRMWARE_CORE_SOURCES})
    get_filename_component(_name ${src} NAME_WE)
    add_test(NAME "rig_firmware_core: freestanding arm-none-eabi build of ${_name}"
             COMMAND ${ARM_NONE_EABI_GXX} -std=c++20 -ffreestanding -fno-exceptions -fno-rtti -mcpu=cortex-m4 -mthumb
                     -Os -Wall -Wextra -Werror -Wpedantic -Wshadow -Wnon-virtual-dtor -I${PROJECT_SOURCE_DIR}
                     -c ${src} -o ${CMAKE_CURRENT_BINARY_DIR}/${_name}.arm.o)
    set_tests_properties("rig_firmware_core: freestanding arm-none-eabi build of ${_name}" PROPERTIES LABELS rig)
  endforeach()
endif()
