# The real V4L2 backend against an emulated capture device: libtimerig_v4l2_emulation.so, loaded
# with LD_PRELOAD, answers the device nodes an emulation file names (emulation_config.hpp) with
# the mock camera's sensor model on the host clock, and serves the bench's rig on a
# pseudo-terminal with the real firmware core (host_time_rig.hpp). Everything else the process
# opens goes to the C library untouched.
include(${CMAKE_SOURCE_DIR}/rig/firmware/core/sources.cmake)
set_property(TARGET timerig_core timerig_pixels PROPERTY POSITION_INDEPENDENT_CODE ON)
add_library(timerig_v4l2_emulation SHARED
  interpose.c
  emulator.cpp
  emulation_config.cpp
  emulated_video_device.cpp
  host_time_rig.cpp
  ${CMAKE_SOURCE_DIR}/drivers/camera/mock/mock_camera_params.cpp
  ${CMAKE_SOURCE_DIR}/drivers/camera/mock/mock_sensor.cpp
  ${CMAKE_SOURCE_DIR}/drivers/camera/v4l2/v4l2_formats.cpp
  ${TIMERIG_FIRMWARE_CORE_SOURCES}
)
target_link_libraries(timerig_v4l2_emulation PRIVATE timerig_pixels timerig_core timerig_rig_protocol util ${CMAKE_DL_LIBS})
set_target_properties(timerig_v4l2_emulation PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set(_emulation_library ${CMAKE_CURRENT_BINARY_DIR}/libtimerig_v4l2_emulation.so)

set(_environment "LD_PRELOAD=${_emulation_library}")
if(TIMERIG_SANITIZE)
  # The preload library comes before the ASan runtime in the library list.
  list(APPEND _environment "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=1:abort_on_error=1")
endif()
timerig_add_test_suite(v4l2_emulation_tests
  SOURCES test_v4l2_emulation.cpp
  LIBS timerig_camera_latency timerig_camera_v4l2
  LABELS camera
  PROPERTIES TIMEOUT 240)
# The environment holds two variables: a list, which the suite's PROPERTIES cannot carry, so it gets
# its own script that ctest includes after discovery.
set(_script "${CMAKE_CURRENT_BINARY_DIR}/v4l2_emulation_environment.cmake")
file(WRITE "${_script}" "if(v4l2_emulation_tests_TESTS)\n  set_tests_properties(\${v4l2_emulation_tests_TESTS} PROPERTIES ENVIRONMENT [==[${_environment}]==])\nendif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${_script}")
add_dependencies(v4l2_emulation_tests timerig_v4l2_emulation timerig)
target_compile_definitions(v4l2_emulation_tests PRIVATE TIMERIG_CLI="$<TARGET_FILE:timerig>")
