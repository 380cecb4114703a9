#include "drivers/camera/mock/mock_camera_params.hpp"

#include <fmt/format.h>

namespace timerig::drivers::camera {

MockCameraParams MockCameraParams::parse(const config::ConfigNode& mock) {
  using config::Range;
  mock.expect_map();
  mock.expect_keys({"width",   "height",       "fps",          "exposure_us",
                    "shutter", "line_time_us", "stamp",        "stamp_offset_us",
                    "clock",   "pipeline",     "noise",        "drop_prob",
                    "led_roi", "led_gain",     "black_level",  "trigger_line",
                    "trigger", "pixel_format", "jpeg_quality", "jpeg_restart_interval"});
  MockCameraParams p;
  p.width = static_cast<int>(mock.integer_or("width", p.width, Range::between(8, 16384)));
  p.height = static_cast<int>(mock.integer_or("height", p.height, Range::between(8, 16384)));
  p.fps = mock.number_or("fps", p.fps, {0.0, 10000.0, true, false});
  p.exposure = from_microseconds(mock.number_or("exposure_us", 4000.0, Range::positive()));
  p.rolling = mock.choice_or("shutter", {"global", "rolling"}, "global") == "rolling";
  p.line_time = from_microseconds(mock.number_or("line_time_us", 0.0, Range::non_negative()));
  if (!p.rolling) {
    p.line_time = Duration{0};
  } else if (p.line_time <= Duration{0}) {
    mock.fail("line_time_us", "a number > 0 for a rolling shutter");
  }
  p.stamp = mock.choice_or("stamp", {"start_of_exposure", "end_of_readout"}, "end_of_readout") == "start_of_exposure"
                ? StampMeaning::start_of_exposure
                : StampMeaning::end_of_readout;
  p.stamp_offset = from_microseconds(mock.number_or("stamp_offset_us", 0.0));
  if (const auto clock = mock.optional_child("clock")) {
    clock->expect_map();
    clock->expect_keys({"offset_s", "drift_ppm", "random_walk_ppm"});
    p.clock_offset_s = clock->number_or("offset_s", 0.0);
    p.clock_drift_ppm = clock->number_or("drift_ppm", 0.0, Range::between(-1e4, 1e4));
    p.clock_random_walk_ppm = clock->number_or("random_walk_ppm", 0.0, Range::non_negative());
  }
  if (const auto trigger = mock.optional_child("trigger")) {
    trigger->expect_map();
    trigger->expect_keys({"delay_us", "jitter_us", "latch_jitter_us"});
    p.trigger_delay = from_microseconds(trigger->number_or("delay_us", 0.0, Range::non_negative()));
    p.trigger_jitter = from_microseconds(trigger->number_or("jitter_us", 0.0, Range::non_negative()));
    p.latch_jitter = from_microseconds(trigger->number_or("latch_jitter_us", 0.0, Range::non_negative()));
  }
  if (const auto pipeline = mock.optional_child("pipeline")) {
    if (!pipeline->is_sequence()) {
      pipeline->fail_here("a list of stages {name, dist, ...}");
    }
    for (const auto& stage : pipeline->items()) {
      stage.expect_map("a stage {name, dist, ...}");
      p.pipeline.push_back({stage.string("name"), stats::parse_distribution(stage, {"name"})});
    }
  }
  p.noise = mock.number_or("noise", 0.0, Range::non_negative());
  p.drop_prob = mock.number_or("drop_prob", 0.0, Range::between(0.0, 0.99));
  p.led_roi = {0, 0, p.width, p.height};
  if (const auto roi = mock.optional_child("led_roi")) {
    roi->expect_map();
    roi->expect_keys({"x", "y", "width", "height"});
    p.led_roi.x = static_cast<int>(roi->integer("x", Range::between(0, p.width - 1)));
    p.led_roi.y = static_cast<int>(roi->integer("y", Range::between(0, p.height - 1)));
    p.led_roi.width = static_cast<int>(roi->integer("width", Range::between(1, p.width - p.led_roi.x)));
    p.led_roi.height = static_cast<int>(roi->integer("height", Range::between(1, p.height - p.led_roi.y)));
  }
  p.led_gain = mock.number_or("led_gain", p.led_gain, Range::non_negative());
  p.black_level = mock.number_or("black_level", p.black_level, Range::between(0, 255));
  p.trigger_line = mock.string_or("trigger_line", "");
  if (mock.has("pixel_format")) {
    const std::string name = mock.string("pixel_format");
    const auto format = parse_pixel_format(name);
    if (!format) {
      mock.fail("pixel_format", "one of " + pixel_format_names());
    }
    if (const auto problem = dimension_problem(*format, p.width, p.height)) {
      mock.fail("pixel_format", fmt::format("a format the {}x{} sensor can deliver ({})", p.width, p.height, *problem));
    }
    p.pixel_format = *format;
  }
  p.jpeg_quality = static_cast<int>(mock.integer_or("jpeg_quality", p.jpeg_quality, Range::between(1, 100)));
  p.jpeg_restart_interval =
      static_cast<int>(mock.integer_or("jpeg_restart_interval", p.jpeg_restart_interval, Range::between(0, 65535)));
  const Duration period = from_seconds(1.0 / p.fps);
  if (p.exposure >= period) {
    mock.fail("exposure_us", fmt::format("an exposure shorter than the frame period ({} us at {} fps)",
                                         to_microseconds(period), p.fps));
  }
  return p;
}

}  // namespace timerig::drivers::camera
