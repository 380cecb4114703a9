# `timerig camera-latency`: LED-flash timing of a camera.
timerig_add_procedure(timerig_camera_latency
  SOURCES led_detector.cpp timing_fit.cpp results.cpp quantile_interval.cpp camera_latency.cpp
  LINKS timerig_conditions timerig_camera timerig_pulse_output opencv_core opencv_imgproc)
