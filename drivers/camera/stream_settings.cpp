#include "drivers/camera/stream_settings.hpp"

#include <nlohmann/json.hpp>

namespace timerig::drivers::camera {

nlohmann::json to_json(const StreamSettings& s) {
  nlohmann::json j = {{"pixel_format", to_string(s.pixel_format)},
                      {"device_format", s.device_format},
                      {"width", s.width},
                      {"height", s.height},
                      {"stride", s.stride},
                      {"bit_depth", s.bit_depth}};
  if (s.fps) {
    j["fps"] = *s.fps;
  }
  if (s.exposure) {
    j["exposure_us"] = to_microseconds(*s.exposure);
  }
  return j;
}

}  // namespace timerig::drivers::camera
