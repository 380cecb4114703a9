#pragma once
// What a camera delivers once configured, read back from the device (the driver may adjust what
// the bench asked for): it goes into the record's provenance.

#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/time/duration.hpp"
#include "drivers/camera/pixel_format.hpp"

namespace timerig::drivers::camera {

struct StreamSettings {
  PixelFormat pixel_format = PixelFormat::mono8;
  std::string device_format;  ///< the device's own name for it ("YUYV", "BayerRG8", "SRGGB10P" ...)
  int width = 0;
  int height = 0;
  int stride = 0;  ///< bytes per row of the first plane (0 for mjpeg)
  int bit_depth = 8;
  std::optional<double> fps;
  std::optional<Duration> exposure;
};

nlohmann::json to_json(const StreamSettings& s);

}  // namespace timerig::drivers::camera
