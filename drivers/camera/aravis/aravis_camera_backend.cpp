// `camera: {driver: aravis, device_id: ID (or device: ID), buffers: 8}`: a GenICam camera through
// Aravis 0.8 (GigE Vision, USB3 Vision, Aravis' fakes), with its software trigger and Line0..3.

#include "drivers/camera/backends.hpp"

namespace timerig::drivers::camera {

CameraBackend aravis_camera_backend() {
  return {"aravis",
          [](const config::DeviceConfig& section, const config::Bench&) -> CameraRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys(camera_section_keys({"device_id", "device", "buffers"}));
            if (node.has("device_id") && node.has("device")) {
              node.fail("device", "either device_id or device, not both");
            }
            const std::string id = node.has("device") ? node.string("device") : node.string_or("device_id", "");
            const auto settings = parse_camera_settings(section, "aravis");
            const auto buffers = static_cast<int>(node.integer_or("buffers", 8, config::Range::between(2, 64)));
            return [=](DeviceContext& context) {
              auto camera = make_aravis_camera(id, settings.model, buffers, context.runtime().clock());
              apply_camera_settings(*camera, settings);
              return Opened<FrameSource>{std::move(camera), {}};
            };
          },
          {kTriggerInputFeature}};
}

}  // namespace timerig::drivers::camera
