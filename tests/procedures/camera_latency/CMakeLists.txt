timerig_add_test_suite(camera_latency_tests
  SOURCES test_camera_latency.cpp test_timing_fit.cpp
  LIBS timerig_camera_latency
  LABELS camera)

# The LED detector against OpenCV's row reduction and full-frame mean.
add_executable(bench_led_profile ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_led_profile.cpp)
target_link_libraries(bench_led_profile PRIVATE timerig_camera_latency)
add_custom_target(run_bench_led_profile COMMAND bench_led_profile DEPENDS bench_led_profile)
add_dependencies(bench run_bench_led_profile)

# The subcommand end to end on the demo bench; its record must follow the schema.
add_test(NAME "camera-latency cli: demo bench"
         COMMAND sh -c "rm -rf cli-out && $<TARGET_FILE:timerig> camera-latency --bench ${CMAKE_SOURCE_DIR}/fixtures/benches/mock.yaml --flashes 60 --out cli-out && /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/support/validate_records.py ${CMAKE_SOURCE_DIR}/fixtures/schema/record.schema.json cli-out/*.json"
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties("camera-latency cli: demo bench" PROPERTIES LABELS "camera;cli" TIMEOUT 300)

# The LED detector in every pixel format against mono8, and the MJPEG region decode against
# cv::imdecode.
add_executable(bench_frame_formats ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_frame_formats.cpp)
target_link_libraries(bench_frame_formats PRIVATE timerig_pixels opencv_imgproc opencv_imgcodecs)
add_custom_target(run_bench_frame_formats COMMAND bench_frame_formats DEPENDS bench_frame_formats)
add_dependencies(bench run_bench_frame_formats)
