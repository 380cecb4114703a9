# The portable firmware core, built for the host (unit tests, sim rig). The MCU/QEMU builds compile
# the same files through sources.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
add_library(timerig_rig_firmware_core STATIC ${TIMERIG_FIRMWARE_CORE_SOURCES})
target_link_libraries(timerig_rig_firmware_core PUBLIC timerig_rig_protocol)
