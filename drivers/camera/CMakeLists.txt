# Cameras: the FrameSource interface, the mock camera on the simulated clock, and the real backends
# (V4L2, Aravis 0.8, libcamera).
add_library(timerig_camera STATIC
  frame.cpp
  mock/mock_camera_params.cpp
  mock/mock_camera.cpp
  camera_factory.cpp
  v4l2/v4l2_camera.cpp
  v4l2/v4l2_stamps.cpp
  aravis/aravis_camera.cpp
  aravis/aravis_control_lost.cpp
  libcamera/libcamera_camera.cpp
)
target_link_libraries(timerig_camera PUBLIC timerig_core timerig_led opencv_core opencv_imgproc
                      PRIVATE PkgConfig::ARAVIS PkgConfig::LIBCAMERA)
