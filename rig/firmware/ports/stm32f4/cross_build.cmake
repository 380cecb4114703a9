# Cross-builds the STM32F4 firmware images as an ExternalProject with arm-none-eabi-gcc, when the
# option TIMERIG_FIRMWARE is ON (the default) and the toolchain is installed. Sets, for the tests
# and the QEMU rig driver:
#   TIMERIG_FIRMWARE_BUILT      TRUE when the images are built
#   TIMERIG_FIRMWARE_DIR        where they land
include_guard(GLOBAL)

set(TIMERIG_FIRMWARE_BUILT FALSE CACHE INTERNAL "")
set(TIMERIG_FIRMWARE_DIR ${CMAKE_BINARY_DIR}/firmware-stm32f4 CACHE INTERNAL "")
if(TIMERIG_FIRMWARE)
  find_program(TIMERIG_ARM_GCC arm-none-eabi-gcc)
  if(TIMERIG_ARM_GCC)
    include(ExternalProject)
    ExternalProject_Add(timerig_firmware_stm32f4
      SOURCE_DIR ${CMAKE_CURRENT_LIST_DIR}
      BINARY_DIR ${TIMERIG_FIRMWARE_DIR}
      CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake
                 -DTIMERIG_SOURCE_ROOT=${CMAKE_SOURCE_DIR} -DTIMERIG_FW_VERSION=${PROJECT_VERSION}
      CMAKE_GENERATOR ${CMAKE_GENERATOR}
      BUILD_COMMAND ${CMAKE_COMMAND} --build ${TIMERIG_FIRMWARE_DIR}
      BUILD_ALWAYS ON
      INSTALL_COMMAND ""
      BUILD_BYPRODUCTS ${TIMERIG_FIRMWARE_DIR}/timerig_fw_qemu.elf ${TIMERIG_FIRMWARE_DIR}/timerig_fw_qemu_19200.elf ${TIMERIG_FIRMWARE_DIR}/timerig_fw_selftest.elf
                       ${TIMERIG_FIRMWARE_DIR}/timerig_fw_board.elf)
    set(TIMERIG_FIRMWARE_BUILT TRUE CACHE INTERNAL "")
    message(STATUS "firmware: cross-building the STM32F4 images with ${TIMERIG_ARM_GCC}")
  else()
    message(STATUS "firmware: arm-none-eabi-gcc not found, the STM32F4 images and their QEMU tests are skipped")
  endif()
endif()
