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
  const std::string model = node.string_or("model", section.driver);
  if (section.driver == "mock") {
    node.expect_keys({"driver", "model", "mock"});
    if (runtime.world() == nullptr) {
      throw BadInput(fmt::format("{}:{}: camera.driver: mock needs a fully simulated bench", node.file(), node.line()));
    }
    return std::make_unique<MockCamera>(mock_params_from_bench(bench), *runtime.world());
  }
  if (section.driver == "v4l2") {
    node.expect_keys({"driver", "model", "device", "buffers"});
    return make_v4l2_camera(node.string_or("device", "/dev/video0"), model,
                            static_cast<int>(node.integer_or("buffers", 4, config::Range::between(2, 32))),
                            runtime.clock());
  }
  if (section.driver == "aravis") {
    // `device:` is the trigger-sync bench's spelling of the id; `trigger`, `exposure_us` and `fps`
    // (the free-running frame rate; under a software trigger, the rate a live adapter triggers at)
    // set the camera up as the bench describes it.
    node.expect_keys({"driver", "model", "device_id", "device", "buffers", "trigger", "exposure_us", "fps"});
    if (node.has("device_id") && node.has("device")) {
      node.fail("device", "either device_id or device, not both");
    }
    const std::string id = node.has("device") ? node.string("device") : node.string_or("device_id", "");
    const std::string trigger = node.choice_or("trigger", {"free_run", "software", "line"}, "free_run");
    auto camera = make_aravis_camera(
        id, model, static_cast<int>(node.integer_or("buffers", 8, config::Range::between(2, 64))), runtime.clock());
    if (node.has("exposure_us")) {
      camera->set_exposure(from_microseconds(node.number("exposure_us", config::Range::positive())));
    }
    if (node.has("fps") && trigger == "free_run") {
      camera->set_frame_rate(node.number("fps", config::Range::positive()));
    }
    if (node.has("trigger")) {
      camera->set_trigger_mode(trigger == "software" ? TriggerMode::software
                               : trigger == "line"   ? TriggerMode::line
                                                     : TriggerMode::free_run);
    }
    return camera;
  }
  if (section.driver == "libcamera") {
    node.expect_keys({"driver", "model", "camera_id"});
    return make_libcamera_camera(node.string_or("camera_id", ""), model, runtime.clock());
  }
  node.fail("driver", "one of mock, v4l2, aravis, libcamera");
}

}  // namespace timerig::drivers::camera
