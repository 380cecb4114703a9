// `camera: {driver: mock, model, mock: {...}}`: the simulated camera, its truth in `mock:`
// (mock_camera_params.hpp), wired to the wires the bench's `led:` and `trigger:` outputs drive.

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/camera/backends.hpp"
#include "drivers/camera/mock/mock_camera.hpp"
#include "drivers/output/pulse_wire.hpp"

namespace timerig::drivers::camera {

CameraBackend mock_camera_backend() {
  return {"mock",
          [](const config::DeviceConfig& section, const config::Bench& bench) -> CameraRegistry::Opener {
            section.node.expect_keys(camera_section_keys({"mock"}));
            const auto settings = parse_camera_settings(section, "mock");
            const auto mock = section.mock();
            if (!mock) {
              section.node.fail("mock", "a `mock:` block with the simulated camera's parameters");
            }
            auto params = MockCameraParams::parse(*mock);
            params.model = settings.model;
            params.led_line = simulated_wire(bench, "led");
            if (params.trigger_line.empty()) {
              params.trigger_line = simulated_wire(bench, "trigger");
            }
            if (settings.trigger && settings.trigger->source != TriggerSource::software &&
                settings.trigger->source != TriggerSource::line0) {
              section.node.fail("trigger", "software or line0: the mock camera has one trigger input");
            }
            return [section, settings, params](DeviceContext& context) {
              sim::SimWorld* world = context.runtime().world();
              if (world == nullptr) {
                throw BadInput(fmt::format("{}:{}: camera.driver: mock needs a fully simulated bench",
                                           section.node.file(), section.node.line()));
              }
              auto camera = std::make_unique<MockCamera>(params, *world);
              apply_camera_settings(*camera, settings);
              return Opened<FrameSource>{std::move(camera), {}};
            };
          },
          {kTriggerInputFeature}};
}

}  // namespace timerig::drivers::camera
