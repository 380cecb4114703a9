# The STM32F4 firmware, a project of its own built with arm-none-eabi.cmake (the host build runs it
# as an ExternalProject, see cross_build.cmake). Three images from one set of sources:
#   timerig_fw_board.elf      STM32F405/407 (or F411 with -DTIMERIG_MCU=F411) on a real board
#   timerig_fw_qemu.elf       the same firmware for qemu-system-arm -M netduinoplus2
#   timerig_fw_qemu_19200.elf the QEMU image with a slow link (edge-flood test)
#   timerig_fw_selftest.elf   on-target checks for QEMU, exit code through semihosting
#
# Inside the host build (a subdirectory of the timerig project) this file only sets up that
# ExternalProject and the board code's host build for its tests (host_build.cmake); standing alone
# with the toolchain file, it is the firmware project.
cmake_minimum_required(VERSION 3.25)
if(DEFINED PROJECT_NAME)
  include(${CMAKE_CURRENT_LIST_DIR}/cross_build.cmake)
  include(${CMAKE_CURRENT_LIST_DIR}/host_build.cmake)
  return()
endif()
project(timerig_firmware LANGUAGES C CXX ASM)

set(TIMERIG_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../../.." CACHE PATH "the timerig repository root")
set(TIMERIG_MCU "F405" CACHE STRING "board part: F405 (also F407) or F411")
set(TIMERIG_FW_VERSION "0.0.0" CACHE STRING "firmware version reported in Identify")
string(REPLACE "." ";" _version_parts ${TIMERIG_FW_VERSION})
list(GET _version_parts 0 _fw_major)
list(GET _version_parts 1 _fw_minor)
list(GET _version_parts 2 _fw_patch)
add_compile_definitions(TIMERIG_FW_VERSION_MAJOR=${_fw_major} TIMERIG_FW_VERSION_MINOR=${_fw_minor}
                        TIMERIG_FW_VERSION_PATCH=${_fw_patch})
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE MinSizeRel)
endif()

add_compile_options(
  -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
  -ffunction-sections -fdata-sections -ffreestanding -g
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions> $<$<COMPILE_LANGUAGE:CXX>:-fno-rtti>
  $<$<COMPILE_LANGUAGE:CXX>:-fno-threadsafe-statics> $<$<COMPILE_LANGUAGE:CXX>:-fno-use-cxa-atexit>
  -Wall -Wextra -Werror -Wpedantic -Wshadow -Wno-missing-field-initializers)
add_link_options(
  -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
  # No C runtime start-up (startup.cpp is ours) and no libstdc++ (Debian ships none for this
  # target, and nothing here needs it); newlib-nano only for memcpy/memset.
  -nostartfiles -nodefaultlibs --specs=nano.specs -Wl,--gc-sections
  -T${CMAKE_CURRENT_SOURCE_DIR}/stm32f4.ld)
include_directories(${TIMERIG_SOURCE_ROOT} ${CMAKE_CURRENT_SOURCE_DIR})

# The portable firmware core: the very files the host's sim rig compiles.
set(_core_sources)
if(EXISTS ${TIMERIG_SOURCE_ROOT}/rig/firmware/core/sources.cmake)
  include(${TIMERIG_SOURCE_ROOT}/rig/firmware/core/sources.cmake)
  set(_core_sources ${TIMERIG_FIRMWARE_CORE_SOURCES})
endif()

set(_port_sources startup.cpp board_clock.cpp housekeeping_tick.cpp rig_timer.cpp usart_link.cpp stm32f4_hal.cpp runtime_support.cpp)

function(timerig_firmware_image name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEFINES" ${ARGN})
  add_executable(${name}.elf ${ARG_SOURCES})
  target_compile_definitions(${name}.elf PRIVATE ${ARG_DEFINES})
  target_link_libraries(${name}.elf PRIVATE c gcc)
  target_link_options(${name}.elf PRIVATE -Wl,-Map=${name}.map)
  set_target_properties(${name}.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stm32f4.ld)
  add_custom_command(TARGET ${name}.elf POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}.elf> ${name}.bin
    COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${name}.elf>
    VERBATIM)
endfunction()

if(_core_sources)
  timerig_firmware_image(timerig_fw_board
    SOURCES ${_port_sources} timing_io_board.cpp main.cpp ${_core_sources}
    DEFINES TIMERIG_MCU_${TIMERIG_MCU})
  timerig_firmware_image(timerig_fw_qemu
    SOURCES ${_port_sources} timing_io_qemu.cpp main.cpp ${_core_sources}
    DEFINES TIMERIG_QEMU)
  # The same QEMU image with a 19200-baud link: the bottleneck the edge-flood test needs. QEMU on a
  # loaded host takes only a few hundred distinct input interrupts a second (closer edges merge in
  # its interrupt controller), which a 115200-baud link (~430 edge reports a second) drains without
  # loss; 19200 baud carries ~70.
  timerig_firmware_image(timerig_fw_qemu_19200
    SOURCES ${_port_sources} timing_io_qemu.cpp main.cpp ${_core_sources}
    DEFINES TIMERIG_QEMU TIMERIG_LINK_BAUD=19200)
endif()
timerig_firmware_image(timerig_fw_selftest
  SOURCES ${_port_sources} timing_io_qemu.cpp selftest.cpp semihosting.cpp ${_core_sources}
  DEFINES TIMERIG_QEMU)
