#include "drivers/camera/v4l2/v4l2_sensor_exposure.hpp"

#include <fcntl.h>
#include <linux/v4l2-subdev.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/camera/v4l2/v4l2_ioctl.hpp"

namespace timerig::drivers::camera {

V4l2SensorExposure::V4l2SensorExposure(std::string path) : path_(std::move(path)) {
  fd_ = open(path_.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) {
    throw DeviceError(fmt::format("v4l2 subdevice {}: open: {}", path_, std::strerror(errno)), errno == ENODEV);
  }
}

V4l2SensorExposure::~V4l2SensorExposure() {
  if (fd_ >= 0) {
    close(fd_);
  }
}

Duration V4l2SensorExposure::line_time() const {
  v4l2_ext_control rate{};
  rate.id = V4L2_CID_PIXEL_RATE;
  v4l2_ext_controls controls{};
  controls.which = V4L2_CTRL_WHICH_CUR_VAL;
  controls.count = 1;
  controls.controls = &rate;
  if (xioctl(fd_, VIDIOC_G_EXT_CTRLS, &controls) < 0 || rate.value64 <= 0) {
    throw DeviceError(fmt::format("v4l2 subdevice {}: no V4L2_CID_PIXEL_RATE ({}): cannot turn exposure_us into lines",
                                  path_, std::strerror(errno)));
  }
  v4l2_control hblank{V4L2_CID_HBLANK, 0};
  if (xioctl(fd_, VIDIOC_G_CTRL, &hblank) < 0) {
    throw DeviceError(fmt::format("v4l2 subdevice {}: no V4L2_CID_HBLANK ({}): cannot turn exposure_us into lines",
                                  path_, std::strerror(errno)));
  }
  v4l2_subdev_format format{};
  format.which = V4L2_SUBDEV_FORMAT_ACTIVE;
  format.pad = 0;
  if (xioctl(fd_, VIDIOC_SUBDEV_G_FMT, &format) < 0 || format.format.width == 0) {
    throw DeviceError(fmt::format("v4l2 subdevice {}: VIDIOC_SUBDEV_G_FMT: {}", path_, std::strerror(errno)));
  }
  const double line_pixels = static_cast<double>(format.format.width) + std::max(0, hblank.value);
  return from_seconds(line_pixels / static_cast<double>(rate.value64));
}

void V4l2SensorExposure::set(Duration exposure) {
  const Duration line = line_time();
  const auto lines = std::max<std::int64_t>(
      1, std::llround(static_cast<double>(exposure.count()) / static_cast<double>(line.count())));
  v4l2_control control{V4L2_CID_EXPOSURE, static_cast<std::int32_t>(lines)};
  if (xioctl(fd_, VIDIOC_S_CTRL, &control) < 0) {
    throw DeviceError(
        fmt::format("v4l2 subdevice {}: V4L2_CID_EXPOSURE = {} lines: {}", path_, lines, std::strerror(errno)));
  }
}

std::optional<Duration> V4l2SensorExposure::get() const {
  v4l2_control control{V4L2_CID_EXPOSURE, 0};
  if (xioctl(fd_, VIDIOC_G_CTRL, &control) < 0) {
    return std::nullopt;
  }
  try {
    return line_time() * control.value;
  } catch (const DeviceError&) {
    return std::nullopt;
  }
}

}  // namespace timerig::drivers::camera
