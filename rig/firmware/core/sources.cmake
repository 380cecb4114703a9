# The firmware core's sources, for this build and for the cross-builds of the MCU and QEMU ports:
#   include(${TIMERIG_ROOT}/rig/firmware/core/sources.cmake)
#   add_executable(fw ${TIMERIG_FIRMWARE_CORE_SOURCES} ...)  # include directory: the repository root
set(TIMERIG_FIRMWARE_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/firmware_core.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pulse_scheduler.cpp)
