# Cameras. The capability: the FrameSource interface, frames, the keys every camera section takes
# and the registry type (timerig_camera). Each backend is its own target in its own folder, and
# timerig_camera_backends lists them all (camera_backends.cpp): a procedure links the capability,
# a session the list.
add_library(timerig_camera STATIC
  frame.cpp
  camera_settings.cpp
)
target_link_libraries(timerig_camera PUBLIC timerig_core opencv_core)

add_library(timerig_camera_mock STATIC mock/mock_camera_params.cpp mock/mock_camera.cpp mock/mock_camera_backend.cpp)
target_link_libraries(timerig_camera_mock PUBLIC timerig_camera opencv_core opencv_imgproc)

add_library(timerig_camera_v4l2 STATIC v4l2/v4l2_camera.cpp v4l2/v4l2_stamps.cpp v4l2/v4l2_camera_backend.cpp)
target_link_libraries(timerig_camera_v4l2 PUBLIC timerig_camera)

add_library(timerig_camera_aravis STATIC aravis/aravis_camera.cpp aravis/aravis_control_lost.cpp
                                         aravis/aravis_camera_backend.cpp)
target_link_libraries(timerig_camera_aravis PUBLIC timerig_camera PRIVATE PkgConfig::ARAVIS)

add_library(timerig_camera_libcamera STATIC libcamera/libcamera_camera.cpp libcamera/libcamera_camera_backend.cpp)
target_link_libraries(timerig_camera_libcamera PUBLIC timerig_camera PRIVATE PkgConfig::LIBCAMERA)

add_library(timerig_camera_backends STATIC camera_backends.cpp)
target_link_libraries(timerig_camera_backends PUBLIC timerig_camera timerig_camera_mock timerig_camera_v4l2
                                                     timerig_camera_aravis timerig_camera_libcamera)
