# Cameras. The capability: the FrameSource interface, frames, the keys every camera section takes
# (the stream request among them) and the registry type (timerig_camera). Each backend is its own
# target in its own folder, and timerig_camera_backends lists them all (camera_backends.cpp): a
# procedure links the capability, a session the list.

# Pixel formats and how the LED detector reads them (row sums in place, MJPEG region decode): its
# own small library so the fuzzer links it without any camera stack.
add_library(timerig_pixels STATIC
  frame.cpp
  pixel_format.cpp
  row_sums.cpp
  intensity_view.cpp
  intensity_reader.cpp
  libjpeg_errors.cpp
  jpeg_restart_cutter.cpp
  mjpeg_decoder.cpp
  frame_encoder.cpp
)
target_link_libraries(timerig_pixels PUBLIC opencv_core fmt::fmt PRIVATE PkgConfig::LIBJPEG)

add_library(timerig_camera STATIC
  camera_settings.cpp
  stream_request.cpp
  stream_settings.cpp
)
target_link_libraries(timerig_camera PUBLIC timerig_pixels timerig_core opencv_core)

add_library(timerig_camera_mock STATIC mock/mock_camera_params.cpp mock/mock_sensor.cpp mock/mock_camera.cpp
                                       mock/mock_camera_backend.cpp)
target_link_libraries(timerig_camera_mock PUBLIC timerig_camera opencv_core opencv_imgproc)

add_library(timerig_camera_v4l2 STATIC v4l2/v4l2_options.cpp v4l2/v4l2_formats.cpp v4l2/v4l2_sensor_exposure.cpp
                                       v4l2/v4l2_camera.cpp v4l2/v4l2_stamps.cpp v4l2/v4l2_camera_backend.cpp)
target_link_libraries(timerig_camera_v4l2 PUBLIC timerig_camera)

add_library(timerig_camera_aravis STATIC aravis/aravis_options.cpp aravis/aravis_camera.cpp
                                         aravis/aravis_control_lost.cpp aravis/aravis_camera_backend.cpp)
target_link_libraries(timerig_camera_aravis PUBLIC timerig_camera PRIVATE PkgConfig::ARAVIS)

add_library(timerig_camera_libcamera STATIC libcamera/libcamera_options.cpp libcamera/libcamera_camera.cpp
                                            libcamera/libcamera_camera_backend.cpp)
target_link_libraries(timerig_camera_libcamera PUBLIC timerig_camera PRIVATE PkgConfig::LIBCAMERA)

add_library(timerig_camera_backends STATIC camera_backends.cpp)
target_link_libraries(timerig_camera_backends PUBLIC timerig_camera timerig_camera_mock timerig_camera_v4l2
                                                     timerig_camera_aravis timerig_camera_libcamera)
