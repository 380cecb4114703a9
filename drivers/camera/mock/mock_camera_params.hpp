#pragma once
// The ground truth of a mock camera, read from the bench's `camera: {driver: mock, mock: {...}}`.
//
//   width, height, fps            sensor size and free-running frame rate
//   exposure_us                   exposure of every row
//   shutter: global|rolling       rolling: row r starts line_time_us after row r-1
//   line_time_us                  (rolling only; a global shutter has 0)
//   stamp: start_of_exposure|end_of_readout, stamp_offset_us
//                                 what the driver stamp marks, plus a constant offset
//   clock: {offset_s, drift_ppm, random_walk_ppm}
//                                 the camera's own clock, for the embedded stamp (start of exposure)
//   pipeline: [{name, <distribution>}, ...]   latency stages from end of readout to host arrival
//   noise                         pixel noise, DN (one sigma)
//   drop_prob                     probability that a frame never reaches the host
//   led_roi: {x, y, width, height}  where the LED's light falls on the sensor
//   led_gain                      DN per millisecond of LED light (level 1) collected by a row
//   black_level                   DN of a dark pixel (default 16)
//   trigger_line                  world line whose edges start exposures in line-trigger mode
//                                 (default: the wire the bench's `trigger:` output drives)
//   trigger: {delay_us, jitter_us, latch_jitter_us}
//                                 a trigger starts the exposure delay_us later (normal jitter), and
//                                 the camera latches the trigger edge in its own clock (with
//                                 latch_jitter_us) as a GenICam frame-trigger event would; all 0 unless set
//   pixel_format                  the format frames are delivered in (pixel_format.hpp; default
//                                 mono8; mono16 carries 12 bits)
//   jpeg_quality                  1..100, for mjpeg (default 85)
//   jpeg_restart_interval         MCUs (16x8 pixels) between restart markers, for mjpeg (default 0:
//                                 none); what a camera's encoder writes in its DRI segment

#include <string>
#include <vector>

#include "core/config/config_node.hpp"
#include "core/stats/distribution.hpp"
#include "core/time/duration.hpp"
#include "drivers/camera/frame.hpp"
#include "drivers/camera/frame_source.hpp"

namespace timerig::drivers::camera {

struct PipelineStage {
  std::string name;
  stats::DistributionPtr latency;
};

struct MockCameraParams {
  int width = 640;
  int height = 480;
  double fps = 30.0;
  Duration exposure = microseconds(4000);
  bool rolling = false;
  Duration line_time{0};
  StampMeaning stamp = StampMeaning::end_of_readout;
  Duration stamp_offset{0};
  double clock_offset_s = 0.0;
  double clock_drift_ppm = 0.0;
  double clock_random_walk_ppm = 0.0;
  Duration trigger_delay{0};
  Duration trigger_jitter{0};
  Duration latch_jitter{0};
  std::vector<PipelineStage> pipeline;
  double noise = 0.0;
  double drop_prob = 0.0;
  Roi led_roi{0, 0, 0, 0};
  double led_gain = 100.0;
  double black_level = 16.0;
  std::string led_line;      ///< filled by the factory from the bench's `led:` section
  std::string trigger_line;  ///< empty: no trigger input wired
  std::string model = "mock";
  PixelFormat pixel_format = PixelFormat::mono8;
  int jpeg_quality = 85;
  int jpeg_restart_interval = 0;

  /// Reads the `mock:` block; errors name file, line and key.
  static MockCameraParams parse(const config::ConfigNode& mock);
};

}  // namespace timerig::drivers::camera
