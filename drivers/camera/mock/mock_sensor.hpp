#pragma once
// The mock camera's sensor, shared by the mock camera on the simulated clock and the emulated V4L2
// device on the host clock: the light each pixel collects during one exposure. Row r exposes over
// [start + r * line_time, start + r * line_time + exposure] and integrates the LED wire's level over
// that window (a short pulse lights exactly the rows that were exposing, partly at partial
// overlap) inside the LED region, on top of the black level and Gaussian noise. Behind a Bayer
// mosaic the LED (white) reaches each site through its colour filter: green 1, red 0.6, blue 0.45.
// The result is CV_32FC1 in 8-bit DN, before quantization (FrameEncoder).

#include <functional>

#include <opencv2/core.hpp>

#include "core/time/duration.hpp"
#include "core/time/timestamp.hpp"
#include "drivers/camera/mock/mock_camera_params.hpp"

namespace timerig::drivers::camera {

/// The LED's light collected over [t0, t1), in level-seconds (SimLine::integral on a simulated
/// bench; the emulated device's LED timeline on the host clock).
using LightIntegral = std::function<double(SimTime t0, SimTime t1)>;

/// Light of one exposure starting at `start`; an empty `led`: no LED wired.
cv::Mat render_light(const MockCameraParams& params, const LightIntegral& led, SimTime start, Duration exposure,
                     double gain, cv::RNG& noise);

/// The colour filter's response to white light at a site of a Bayer format (1 for other formats).
double colour_response(PixelFormat format, int row, int column);

}  // namespace timerig::drivers::camera
