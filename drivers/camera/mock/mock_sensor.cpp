#include "drivers/camera/mock/mock_sensor.hpp"

namespace timerig::drivers::camera {

double colour_response(PixelFormat format, int row, int column) {
  if (!is_bayer(format)) {
    return 1.0;
  }
  if (column % 2 == bayer_green_column(format, row)) {
    return 1.0;
  }
  // The non-green site of the top row is red in RGGB/GRBG, blue in BGGR/GBRG; the next row has the other.
  const bool red_on_even_rows = format != PixelFormat::bayer_bggr8 && format != PixelFormat::bayer_gbrg8;
  return (red_on_even_rows == (row % 2 == 0)) ? 0.6 : 0.45;
}

cv::Mat render_light(const MockCameraParams& params, const LightIntegral& led, SimTime start, Duration exposure,
                     double gain, cv::RNG& noise) {
  cv::Mat light(params.height, params.width, CV_32F);
  noise.fill(light, cv::RNG::NORMAL, params.black_level, params.noise * gain);
  if (!led) {
    return light;
  }
  const Roi& roi = params.led_roi;
  const bool mosaic = is_bayer(params.pixel_format);
  for (int r = roi.y; r < roi.y + roi.height; ++r) {
    const SimTime row_start = start + params.line_time * r;
    const double collected_ms = led(row_start, row_start + exposure) * 1e3;
    if (collected_ms <= 0.0) {
      continue;
    }
    auto* row = light.ptr<float>(r);
    const double add = collected_ms * params.led_gain * gain;
    for (int c = roi.x; c < roi.x + roi.width; ++c) {
      row[c] += static_cast<float>(mosaic ? add * colour_response(params.pixel_format, r, c) : add);
    }
  }
  return light;
}

}  // namespace timerig::drivers::camera
