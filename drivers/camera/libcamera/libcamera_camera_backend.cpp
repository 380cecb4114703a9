// `camera: {driver: libcamera, camera_id: ID, pixel_format, width, height, fps, exposure_us}`:
// libcamera 0.0.3 (libcamera_options.hpp), which has no trigger control.

#include "drivers/camera/backends.hpp"
#include "drivers/camera/stream_request.hpp"

namespace timerig::drivers::camera {

CameraBackend libcamera_camera_backend() {
  return {"libcamera", [](const config::DeviceConfig& section, const config::Bench&) -> CameraRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys(stream_request_keys(camera_section_keys({"camera_id"})));
            // No model named: the camera's id.
            const auto settings = parse_camera_settings(section, "");
            if (settings.trigger) {
              node.fail("trigger", "free_run: libcamera has no trigger control");
            }
            LibcameraOptions o;
            o.camera_id = node.string_or("camera_id", "");
            o.model = settings.model;
            o.stream = settings.stream;
            return [o, settings](DeviceContext& context) {
              auto camera = make_libcamera_camera(o, context.runtime().clock());
              apply_trigger_settings(*camera, settings);
              return Opened<FrameSource>{std::move(camera), {}};
            };
          }};
}

}  // namespace timerig::drivers::camera
