# The procedures' tests, one folder per procedure; device loss across them here.
foreach(part camera_latency clock_sync commission conditions monitor pps trigger_sync)
  add_subdirectory(${part})
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/device_loss.cmake)
