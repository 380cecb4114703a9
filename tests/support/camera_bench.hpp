#pragma once
// Bench files for the camera tests, written to a temporary folder so that every test reads its
// camera the way the CLI does (through the bench parser and the factories).

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include "tests/support/scratch_dir.hpp"

namespace timerig::test {

struct MockCameraSpec {
  std::string shutter = "rolling";
  double line_time_us = 30;
  std::string stamp = "end_of_readout";
  double stamp_offset_us = 150;
  double exposure_us = 4000;
  std::string pipeline = R"(
      - {name: dma, dist: fixed, value_us: 900}
      - {name: queue, dist: uniform, min_ms: 0.5, max_ms: 3}
      - {name: usb, dist: lognormal, median_ms: 4, sigma: 0.25})";
  double led_gain = 180;
  double drop_prob = 0.002;
  std::string pixel_format = "mono8";
  int jpeg_restart_interval = 0;  ///< mjpeg: MCUs between restart markers (0: none)
  std::string extra;              ///< further bench sections
};

inline std::string write_camera_bench(const std::string& tag, const MockCameraSpec& s) {
  const auto path = scratch_dir("camera-" + tag) / "bench.yaml";
  std::ofstream out(path);
  out << fmt::format(R"(bench: camera-test
seed: 11
camera:
  driver: mock
  model: test-cam
  mock:
    width: 320
    height: 240
    fps: 30
    exposure_us: {}
    shutter: {}
    line_time_us: {}
    stamp: {}
    stamp_offset_us: {}
    clock: {{offset_s: 1000.0, drift_ppm: -12.0}}
    pipeline:{}
    noise: 2.0
    drop_prob: {}
    led_roi: {{x: 150, y: 0, width: 40, height: 240}}
    led_gain: {}
    pixel_format: {}
    jpeg_restart_interval: {}
led: {{driver: mock, mock: {{jitter_us: 2}}}}
{}
)",
                     s.exposure_us, s.shutter, s.line_time_us, s.stamp, s.stamp_offset_us, s.pipeline, s.drop_prob,
                     s.led_gain, s.pixel_format, s.jpeg_restart_interval, s.extra);
  return path.string();
}

}  // namespace timerig::test
