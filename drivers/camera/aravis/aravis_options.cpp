#include "drivers/camera/aravis/aravis_options.hpp"

namespace timerig::drivers::camera {

AravisOptions parse_aravis_options(const config::ConfigNode& camera) {
  camera.expect_keys(stream_request_keys({"driver", "model", "device_id", "device", "buffers", "trigger"}));
  if (camera.has("device_id") && camera.has("device")) {
    camera.fail("device", "either device_id or device, not both");
  }
  AravisOptions o;
  o.device_id = camera.has("device") ? camera.string("device") : camera.string_or("device_id", "");
  o.model = camera.string_or("model", "");
  o.buffers = static_cast<int>(camera.integer_or("buffers", o.buffers, config::Range::between(2, 64)));
  if (camera.has("trigger")) {
    const std::string t = camera.choice("trigger", {"free_run", "software", "line"});
    o.trigger = t == "software" ? TriggerMode::software : t == "line" ? TriggerMode::line : TriggerMode::free_run;
  }
  o.stream = parse_stream_request(camera);
  return o;
}

}  // namespace timerig::drivers::camera
