#pragma once
// An Aravis (GenICam) camera as a bench describes it:
//   camera: {driver: aravis, device_id: ID (or device: ID), buffers: 8,
//            trigger: free_run|software|line, pixel_format, width, height, fps, exposure_us, model}
// `fps` is the free-running frame rate (under a software trigger, the rate a live adapter
// triggers at, so it is not written to the camera).

#include <optional>
#include <string>

#include "core/config/config_node.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/stream_request.hpp"

namespace timerig::drivers::camera {

struct AravisOptions {
  std::string device_id;  ///< empty: the first camera found
  std::string model;      ///< empty: the camera's model name
  int buffers = 8;
  std::optional<TriggerMode> trigger;
  StreamRequest stream;
};

/// Reads a `camera: {driver: aravis, ...}` section; errors name file, line and key.
AravisOptions parse_aravis_options(const config::ConfigNode& camera);

}  // namespace timerig::drivers::camera
