#pragma once
// Builds the bench's camera from its `camera:` section: `driver: mock` (the simulated camera, whose
// `mock:` block is its truth), `v4l2`, `aravis` or `libcamera`, each read by its backend's own
// parse function (v4l2_options.hpp, aravis_options.hpp, libcamera_options.hpp). Every driver takes
// `model:`, the key of the per-model calibration.

#include <memory>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/mock/mock_camera_params.hpp"

namespace timerig::drivers::camera {

std::unique_ptr<FrameSource> make_frame_source(const config::Bench& bench, Runtime& runtime);

/// The mock's parameters with the bench's wiring applied (LED line, trigger line, model).
MockCameraParams mock_params_from_bench(const config::Bench& bench);

}  // namespace timerig::drivers::camera
