#include <fmt/format.h>

#include "drivers/camera/camera_registry.hpp"

namespace timerig::drivers::camera {

std::string to_string(TriggerSource source) {
  switch (source) {
    case TriggerSource::software:
      return "software";
    case TriggerSource::line0:
      return "line0";
    case TriggerSource::line1:
      return "line1";
    case TriggerSource::line2:
      return "line2";
    case TriggerSource::line3:
      return "line3";
  }
  return "software";
}

std::string to_string(TriggerActivation activation) {
  return activation == TriggerActivation::rising_edge ? "rising_edge" : "falling_edge";
}

std::vector<std::string> camera_section_keys(std::vector<std::string> backend_keys) {
  for (const char* key : {"driver", "model", "trigger", "trigger_activation", "exposure_us", "fps"}) {
    backend_keys.emplace_back(key);
  }
  return backend_keys;
}

CameraSettings parse_camera_settings(const config::DeviceConfig& section, const std::string& default_model) {
  const auto& node = section.node;
  CameraSettings s;
  s.model = node.string_or("model", default_model);
  const auto trigger =
      node.choice_or("trigger", {"free_run", "software", "line", "line0", "line1", "line2", "line3"}, "free_run");
  s.free_run_asked = node.has("trigger") && trigger == "free_run";
  if (trigger == "software") {
    s.trigger = TriggerInput{TriggerSource::software, TriggerActivation::rising_edge};
  } else if (trigger != "free_run") {
    const int line = trigger == "line" ? 0 : trigger.back() - '0';
    s.trigger = TriggerInput{static_cast<TriggerSource>(static_cast<int>(TriggerSource::line0) + line),
                             TriggerActivation::rising_edge};
  }
  if (node.has("trigger_activation")) {
    if (!s.trigger || s.trigger->source == TriggerSource::software) {
      node.fail("trigger_activation", "no trigger_activation without a line trigger (trigger: line0..line3)");
    }
    s.trigger->activation = node.choice("trigger_activation", {"rising_edge", "falling_edge"}) == "falling_edge"
                                ? TriggerActivation::falling_edge
                                : TriggerActivation::rising_edge;
  }
  s.stream = parse_stream_request(node);
  s.exposure = s.stream.exposure;
  s.fps = s.stream.fps;
  return s;
}

void apply_camera_settings(FrameSource& camera, const CameraSettings& settings) {
  if (settings.exposure) {
    camera.set_exposure(*settings.exposure);
  }
  if (settings.fps && !settings.trigger) {
    camera.set_frame_rate(*settings.fps);
  }
  apply_trigger_settings(camera, settings);
}

void apply_trigger_settings(FrameSource& camera, const CameraSettings& settings) {
  if (settings.trigger) {
    camera.set_trigger_input(*settings.trigger);
  } else if (settings.free_run_asked) {
    camera.set_trigger_mode(TriggerMode::free_run);
  }
}

}  // namespace timerig::drivers::camera
