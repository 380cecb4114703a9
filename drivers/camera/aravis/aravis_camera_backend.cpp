// `camera: {driver: aravis, device_id: ID (or device: ID), buffers: 8, pixel_format, width, height,
// fps, exposure_us}`: a GenICam camera through Aravis 0.8 (GigE Vision, USB3 Vision, Aravis' fakes),
// with its software trigger and Line0..3 (aravis_options.hpp).

#include "drivers/camera/backends.hpp"
#include "drivers/camera/stream_request.hpp"

namespace timerig::drivers::camera {

CameraBackend aravis_camera_backend() {
  return {"aravis",
          [](const config::DeviceConfig& section, const config::Bench&) -> CameraRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys(stream_request_keys(camera_section_keys({"device_id", "device", "buffers"})));
            if (node.has("device_id") && node.has("device")) {
              node.fail("device", "either device_id or device, not both");
            }
            // No model named: the camera's own model name.
            const auto settings = parse_camera_settings(section, "");
            AravisOptions o;
            o.device_id = node.has("device") ? node.string("device") : node.string_or("device_id", "");
            o.model = settings.model;
            o.buffers = static_cast<int>(node.integer_or("buffers", o.buffers, config::Range::between(2, 64)));
            o.stream = settings.stream;
            // Under a trigger, `fps` is the rate a live adapter triggers at: not the camera's to know.
            if (settings.trigger) {
              o.stream.fps.reset();
            }
            return [o, settings](DeviceContext& context) {
              auto camera = make_aravis_camera(o, context.runtime().clock());
              apply_trigger_settings(*camera, settings);
              return Opened<FrameSource>{std::move(camera), {}};
            };
          },
          {kTriggerInputFeature}};
}

}  // namespace timerig::drivers::camera
