#include "drivers/camera/camera_factory.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/sim/wiring.hpp"
#include "drivers/camera/backends.hpp"
#include "drivers/camera/mock/mock_camera.hpp"
#include "drivers/led/led_factory.hpp"

namespace timerig::drivers::camera {

MockCameraParams mock_params_from_bench(const config::Bench& bench) {
  const auto& section = bench.device("camera");
  const auto mock = section.mock();
  if (!mock) {
    section.node.fail("mock", "a `mock:` block with the simulated camera's parameters");
  }
  auto params = MockCameraParams::parse(*mock);
  params.model = section.node.string_or("model", "mock");
  if (bench.has("led")) {
    params.led_line = drivers::led_world_line(bench.device("led"));
  }
  if (params.trigger_line.empty() && bench.has("trigger") && bench.device("trigger").driver == "rig") {
    params.trigger_line = sim::rig_output_line(
        static_cast<int>(bench.device("trigger").node.integer("channel", config::Range::between(0, 63))));
  }
  return params;
}

std::unique_ptr<FrameSource> make_frame_source(const config::Bench& bench, Runtime& runtime) {
  const auto& section = bench.device("camera");
  const auto& node = section.node;
  if (section.driver == "mock") {
    node.expect_keys({"driver", "model", "mock"});
    if (runtime.world() == nullptr) {
      throw BadInput(fmt::format("{}:{}: camera.driver: mock needs a fully simulated bench", node.file(), node.line()));
    }
    return std::make_unique<MockCamera>(mock_params_from_bench(bench), *runtime.world());
  }
  if (section.driver == "v4l2") {
    return make_v4l2_camera(parse_v4l2_options(node), runtime.clock());
  }
  if (section.driver == "aravis") {
    return make_aravis_camera(parse_aravis_options(node), runtime.clock());
  }
  if (section.driver == "libcamera") {
    return make_libcamera_camera(parse_libcamera_options(node), runtime.clock());
  }
  node.fail("driver", "one of mock, v4l2, aravis, libcamera");
}

}  // namespace timerig::drivers::camera
