// `camera: {driver: v4l2, device: /dev/videoN, buffers: 4, subdevice: /dev/v4l-subdev0, pixel_format,
// width, height, fps, exposure_us}`: V4L2 mmap streaming (v4l2_options.hpp). V4L2 has no standard
// trigger control, so the camera only free-runs.

#include "drivers/camera/backends.hpp"
#include "drivers/camera/stream_request.hpp"

namespace timerig::drivers::camera {

CameraBackend v4l2_camera_backend() {
  return {"v4l2", [](const config::DeviceConfig& section, const config::Bench&) -> CameraRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys(stream_request_keys(camera_section_keys({"device", "buffers", "subdevice"})));
            // No model named: the card name the driver reports.
            const auto settings = parse_camera_settings(section, "");
            if (settings.trigger) {
              node.fail("trigger", "free_run: V4L2 has no trigger input");
            }
            V4l2Options o;
            o.device = node.string_or("device", o.device);
            o.model = settings.model;
            o.buffers = static_cast<int>(node.integer_or("buffers", o.buffers, config::Range::between(2, 32)));
            o.subdevice = node.string_or("subdevice", "");
            o.stream = settings.stream;
            return [o, settings](DeviceContext& context) {
              auto camera = make_v4l2_camera(o, context.runtime().clock());
              apply_trigger_settings(*camera, settings);
              return Opened<FrameSource>{std::move(camera), {}};
            };
          }};
}

}  // namespace timerig::drivers::camera
