timerig_add_test_suite(camera_tests
  SOURCES
    test_mock_camera.cpp
    test_v4l2_stamps.cpp
    test_pixel_formats.cpp
    test_jpeg_restart_cutter.cpp
    test_libcamera_stamps.cpp
  LIBS timerig_camera_latency timerig_camera_mock timerig_output_mock timerig_camera_v4l2 timerig_camera_libcamera
       opencv_imgcodecs
  LABELS camera)

# Real cameras: each live test reports "skipped" (77) with its reason when the machine has none.
add_executable(live_camera_test live_camera_test.cpp)
target_link_libraries(live_camera_test PRIVATE timerig_camera_v4l2 timerig_camera_libcamera)
foreach(backend libcamera v4l2)
  add_test(NAME "camera live: ${backend}" COMMAND live_camera_test ${backend})
  set_tests_properties("camera live: ${backend}" PROPERTIES SKIP_RETURN_CODE 77 LABELS camera TIMEOUT 60)
endforeach()

include(${CMAKE_CURRENT_SOURCE_DIR}/aravis.cmake)
