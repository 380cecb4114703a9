#pragma once
// What a bench asks of a camera's stream, the same keys for every real backend:
//   camera: {pixel_format, width, height, fps, exposure_us}
// (unset: the device keeps its own choice). What it then delivers is a StreamSettings.

#include <optional>
#include <string>
#include <vector>

#include "core/config/config_node.hpp"
#include "core/time/duration.hpp"
#include "drivers/camera/pixel_format.hpp"

namespace timerig::drivers::camera {

struct StreamRequest {
  std::optional<PixelFormat> pixel_format;
  std::optional<int> width;
  std::optional<int> height;
  std::optional<double> fps;
  std::optional<Duration> exposure;  ///< manual exposure (auto exposure off)
};

/// The keys parse_stream_request reads, to add to a backend's own for expect_keys.
std::vector<std::string> stream_request_keys(std::vector<std::string> backend_keys);
/// Reads the request from a `camera:` section; errors name file, line and key.
StreamRequest parse_stream_request(const config::ConfigNode& camera);

}  // namespace timerig::drivers::camera
