#pragma once
// What the emulated devices are, read from the YAML file named by $TIMERIG_V4L2_EMULATION:
//
//   video: /dev/video-emulated        the capture node the shim answers at
//   subdevice: /dev/v4l-subdev-emu    optional: a sensor subdevice (V4L2_CID_EXPOSURE in lines)
//   serial: /dev/tty-rig-emulated     optional: the rig's serial port (a pseudo-terminal whose
//                                     other end runs the rig firmware core on the host clock)
//   formats: [YUYV, MJPG]             the fourccs VIDIOC_ENUM_FMT lists, in order (the first is
//                                     the default; any fourcc may be listed, readable or not)
//   multiplanar: false                V4L2_CAP_VIDEO_CAPTURE_MPLANE instead of VIDEO_CAPTURE
//   stride_padding: 0                 bytes the driver adds to every row
//   drop_sequences: [40, 41]          sequence numbers the device counts but never delivers
//   truth: PATH                       where the ground truth goes when the capture node closes
//   seed: 1
//   sensor: {...}                     the mock camera's truth model (mock_camera_params.hpp):
//                                     width/height are the sensor's size; format, size and rate
//                                     follow the application's S_FMT / S_PARM
//   rig: {drift_ppm: 0, led_channel: 0}   the rig's oscillator and the output the LED hangs on

#include <cstdint>
#include <string>
#include <vector>

#include "drivers/camera/mock/mock_camera_params.hpp"

namespace timerig::test::v4l2_emulation {

struct RigConfig {
  double drift_ppm = 0.0;
  std::uint32_t timer_hz = 1'000'000;
  int led_channel = 0;
};

struct EmulationConfig {
  std::string video;
  std::string subdevice;
  std::string serial;
  std::vector<std::uint32_t> formats;
  bool multiplanar = false;
  std::size_t stride_padding = 0;
  std::vector<std::uint64_t> drop_sequences;
  std::string truth;
  std::uint64_t seed = 1;
  drivers::camera::MockCameraParams sensor;
  RigConfig rig;
};

/// Reads the file; ConfigError (file:line:key) on anything it cannot use.
EmulationConfig load_emulation_config(const std::string& path);

/// "YUYV" -> V4L2_PIX_FMT_YUYV.
std::uint32_t fourcc_from_name(const std::string& name);

}  // namespace timerig::test::v4l2_emulation
