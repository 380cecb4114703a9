// `camera: {driver: v4l2, device: /dev/videoN, buffers: 4}`: V4L2 mmap streaming. V4L2 has no
// standard trigger control, so the camera only free-runs.

#include "drivers/camera/backends.hpp"

namespace timerig::drivers::camera {

CameraBackend v4l2_camera_backend() {
  return {"v4l2", [](const config::DeviceConfig& section, const config::Bench&) -> CameraRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys(camera_section_keys({"device", "buffers"}));
            const auto settings = parse_camera_settings(section, "v4l2");
            if (settings.trigger) {
              node.fail("trigger", "free_run: V4L2 has no trigger input");
            }
            const std::string device = node.string_or("device", "/dev/video0");
            const auto buffers = static_cast<int>(node.integer_or("buffers", 4, config::Range::between(2, 32)));
            return [=](DeviceContext& context) {
              auto camera = make_v4l2_camera(device, settings.model, buffers, context.runtime().clock());
              apply_camera_settings(*camera, settings);
              return Opened<FrameSource>{std::move(camera), {}};
            };
          }};
}

}  // namespace timerig::drivers::camera
