#pragma once
// A libcamera camera as a bench describes it:
//   camera: {driver: libcamera, camera_id: ID, pixel_format, width, height, fps, exposure_us, model}
// (an empty id: the first camera the manager lists).

#include <string>

#include "core/config/config_node.hpp"
#include "drivers/camera/stream_request.hpp"

namespace timerig::drivers::camera {

struct LibcameraOptions {
  std::string camera_id;
  std::string model;  ///< empty: the camera's id
  StreamRequest stream;
};

/// Reads a `camera: {driver: libcamera, ...}` section; errors name file, line and key.
LibcameraOptions parse_libcamera_options(const config::ConfigNode& camera);

}  // namespace timerig::drivers::camera
