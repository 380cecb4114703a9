// `camera: {driver: libcamera, camera_id: ID}`: libcamera 0.0.3, which has no trigger control.

#include "drivers/camera/backends.hpp"

namespace timerig::drivers::camera {

CameraBackend libcamera_camera_backend() {
  return {"libcamera", [](const config::DeviceConfig& section, const config::Bench&) -> CameraRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys(camera_section_keys({"camera_id"}));
            const auto settings = parse_camera_settings(section, "libcamera");
            if (settings.trigger) {
              node.fail("trigger", "free_run: libcamera has no trigger control");
            }
            const std::string id = node.string_or("camera_id", "");
            return [=](DeviceContext& context) {
              auto camera = make_libcamera_camera(id, settings.model, context.runtime().clock());
              apply_camera_settings(*camera, settings);
              return Opened<FrameSource>{std::move(camera), {}};
            };
          }};
}

}  // namespace timerig::drivers::camera
