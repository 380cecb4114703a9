// The camera backends, one line each. A new backend is its own folder with its registry entry
// (declared in backends.hpp) and one line here.

#include "drivers/camera/backends.hpp"

namespace timerig::drivers::camera {

const CameraRegistry& camera_registry() {
  static const CameraRegistry registry("camera", {
                                                     mock_camera_backend(),
                                                     v4l2_camera_backend(),
                                                     aravis_camera_backend(),
                                                     libcamera_camera_backend(),
                                                 });
  return registry;
}

}  // namespace timerig::drivers::camera
