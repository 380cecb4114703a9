# The procedures' tests, one folder per procedure; device loss across them here.
foreach(part camera_latency clock_sync commission conditions monitor pps trigger_sync)
  add_subdirectory(${part})
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/device_loss.cmake)

# Procedures include no backend header (their CMake targets link no backend target either:
# procedures/CMakeLists.txt refuses it when configuring).
add_test(NAME "layering: no file under procedures/ includes a backend header"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_no_backend_includes.sh ${CMAKE_SOURCE_DIR})
set_tests_properties("layering: no file under procedures/ includes a backend header" PROPERTIES LABELS layering)
