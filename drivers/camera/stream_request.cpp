#include "drivers/camera/stream_request.hpp"

namespace timerig::drivers::camera {

std::vector<std::string> stream_request_keys(std::vector<std::string> backend_keys) {
  for (const char* key : {"pixel_format", "width", "height", "fps", "exposure_us"}) {
    backend_keys.emplace_back(key);
  }
  return backend_keys;
}

StreamRequest parse_stream_request(const config::ConfigNode& camera) {
  using config::Range;
  StreamRequest r;
  if (camera.has("pixel_format")) {
    r.pixel_format = parse_pixel_format(camera.string("pixel_format"));
    if (!r.pixel_format) {
      camera.fail("pixel_format", "one of " + pixel_format_names());
    }
  }
  if (camera.has("width")) {
    r.width = static_cast<int>(camera.integer("width", Range::between(1, 16384)));
  }
  if (camera.has("height")) {
    r.height = static_cast<int>(camera.integer("height", Range::between(1, 16384)));
  }
  if (camera.has("fps")) {
    r.fps = camera.number("fps", Range::positive());
  }
  if (camera.has("exposure_us")) {
    r.exposure = from_microseconds(camera.number("exposure_us", Range::positive()));
  }
  if (r.pixel_format && r.width && r.height) {
    if (const auto problem = dimension_problem(*r.pixel_format, *r.width, *r.height)) {
      camera.fail("pixel_format", "a format a " + std::to_string(*r.width) + "x" + std::to_string(*r.height) +
                                      " frame can hold (" + *problem + ")");
    }
  }
  return r;
}

}  // namespace timerig::drivers::camera
