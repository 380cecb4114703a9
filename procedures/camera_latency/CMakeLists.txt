# `timerig camera-latency`: LED-flash timing of a camera.
add_library(timerig_camera_latency STATIC
  led_detector.cpp
  timing_fit.cpp
  results.cpp
  quantile_interval.cpp
  camera_latency.cpp
  led_output.cpp
)
target_link_libraries(timerig_camera_latency PUBLIC timerig_procedures timerig_camera timerig_led timerig_rig_host opencv_core opencv_imgproc)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_camera_latency)
