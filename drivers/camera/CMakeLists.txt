# Cameras: the FrameSource interface, the mock camera on the simulated clock, and the real backends
# (V4L2, Aravis 0.8, libcamera).

# Pixel formats and how the LED detector reads them (row sums in place, MJPEG region decode): its
# own small library so the fuzzer links it without any camera stack.
add_library(timerig_pixels STATIC
  frame.cpp
  pixel_format.cpp
  row_sums.cpp
  intensity_view.cpp
  intensity_reader.cpp
  mjpeg_decoder.cpp
  frame_encoder.cpp
)
target_link_libraries(timerig_pixels PUBLIC opencv_core fmt::fmt PRIVATE PkgConfig::LIBJPEG PkgConfig::TURBOJPEG)

add_library(timerig_camera STATIC
  stream_request.cpp
  stream_settings.cpp
  mock/mock_camera_params.cpp
  mock/mock_sensor.cpp
  mock/mock_camera.cpp
  camera_factory.cpp
  v4l2/v4l2_options.cpp
  v4l2/v4l2_formats.cpp
  v4l2/v4l2_sensor_exposure.cpp
  v4l2/v4l2_camera.cpp
  v4l2/v4l2_stamps.cpp
  aravis/aravis_options.cpp
  aravis/aravis_camera.cpp
  aravis/aravis_control_lost.cpp
  libcamera/libcamera_options.cpp
  libcamera/libcamera_camera.cpp
)
target_link_libraries(timerig_camera PUBLIC timerig_pixels timerig_core timerig_led opencv_core opencv_imgproc
                      PRIVATE PkgConfig::ARAVIS PkgConfig::LIBCAMERA)
