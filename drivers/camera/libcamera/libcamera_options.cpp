#include "drivers/camera/libcamera/libcamera_options.hpp"

namespace timerig::drivers::camera {

LibcameraOptions parse_libcamera_options(const config::ConfigNode& camera) {
  camera.expect_keys(stream_request_keys({"driver", "model", "camera_id"}));
  LibcameraOptions o;
  o.camera_id = camera.string_or("camera_id", "");
  o.model = camera.string_or("model", "");
  o.stream = parse_stream_request(camera);
  return o;
}

}  // namespace timerig::drivers::camera
