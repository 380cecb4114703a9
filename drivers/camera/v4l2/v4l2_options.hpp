#pragma once
// A V4L2 camera as a bench describes it:
//   camera: {driver: v4l2, device: /dev/video0, buffers: 4, subdevice: /dev/v4l-subdev0,
//            pixel_format, width, height, fps, exposure_us, model}
// `subdevice` names the sensor's subdevice node when the exposure control lives there
// (V4L2_CID_EXPOSURE in lines, as on raw MIPI sensors) instead of on the video node.

#include <string>

#include "core/config/config_node.hpp"
#include "drivers/camera/stream_request.hpp"

namespace timerig::drivers::camera {

struct V4l2Options {
  std::string device = "/dev/video0";
  std::string model;  ///< empty: the card name the driver reports
  int buffers = 4;
  std::string subdevice;
  StreamRequest stream;
};

/// Reads a `camera: {driver: v4l2, ...}` section; errors name file, line and key.
V4l2Options parse_v4l2_options(const config::ConfigNode& camera);

}  // namespace timerig::drivers::camera
