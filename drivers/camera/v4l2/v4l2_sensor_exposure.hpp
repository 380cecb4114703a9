#pragma once
// Exposure on a sensor's V4L2 subdevice (/dev/v4l-subdevN), where raw MIPI sensors keep it:
// V4L2_CID_EXPOSURE counts lines, so a time becomes lines through the sensor's line time,
// (active width + V4L2_CID_HBLANK) / V4L2_CID_PIXEL_RATE, read from the same subdevice. Such
// sensors have no auto exposure of their own (that is the ISP's), so setting it is manual exposure.

#include <optional>
#include <string>

#include "core/time/duration.hpp"

namespace timerig::drivers::camera {

class V4l2SensorExposure {
 public:
  /// Opens the subdevice; DeviceError when it cannot be opened.
  explicit V4l2SensorExposure(std::string path);
  ~V4l2SensorExposure();
  V4l2SensorExposure(const V4l2SensorExposure&) = delete;
  V4l2SensorExposure& operator=(const V4l2SensorExposure&) = delete;

  /// The sensor's line time; DeviceError naming the missing control or format.
  [[nodiscard]] Duration line_time() const;
  /// Sets the nearest whole number of lines (at least one).
  void set(Duration exposure);
  /// The exposure the sensor holds, in time.
  [[nodiscard]] std::optional<Duration> get() const;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace timerig::drivers::camera
