#include "drivers/camera/v4l2/v4l2_options.hpp"

namespace timerig::drivers::camera {

V4l2Options parse_v4l2_options(const config::ConfigNode& camera) {
  camera.expect_keys(stream_request_keys({"driver", "model", "device", "buffers", "subdevice"}));
  V4l2Options o;
  o.device = camera.string_or("device", o.device);
  o.model = camera.string_or("model", "");
  o.buffers = static_cast<int>(camera.integer_or("buffers", o.buffers, config::Range::between(2, 32)));
  o.subdevice = camera.string_or("subdevice", "");
  o.stream = parse_stream_request(camera);
  return o;
}

}  // namespace timerig::drivers::camera
