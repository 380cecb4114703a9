#pragma once
// libcamera behind FrameSource. The driver stamp is the request's SensorTimestamp metadata: the
// start of exposure of the sensor's first row, on CLOCK_BOOTTIME, moved onto CLOCK_MONOTONIC by the
// boottime-minus-monotonic offset (time spent suspended) read as the frame arrives. Exposure and
// gain come from the ExposureTime and AnalogueGain metadata. Buffers are mapped once and handed
// out zero-copy; a finished frame's request is queued again on the next pump() after the last copy
// of the frame is released. Controls are applied to every request queued after they are set.

#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/time/clock.hpp"
#include "drivers/camera/frame_source.hpp"

namespace timerig::drivers::camera {

class LibcameraCamera final : public FrameSource {
 public:
  LibcameraCamera(const std::string& camera_id, std::string model, const HostClock& clock);
  ~LibcameraCamera() override;
  LibcameraCamera(const LibcameraCamera&) = delete;
  LibcameraCamera& operator=(const LibcameraCamera&) = delete;

  [[nodiscard]] std::string name() const override { return "libcamera:" + id_; }
  [[nodiscard]] std::string model() const override { return model_; }
  void start() override;
  void stop() override;
  void pump(Duration max_wait) override;
  std::vector<Frame> take_frames() override;
  [[nodiscard]] FrameCounters counters() const override;

  void set_exposure(Duration exposure) override;
  void set_gain(double gain) override;
  void set_frame_rate(double fps) override;
  void set_trigger_mode(TriggerMode mode) override;
  void software_trigger() override;
  void set_roi(const Roi& roi) override;
  [[nodiscard]] std::optional<Duration> exposure() const override;
  [[nodiscard]] std::optional<double> frame_rate() const override;

  /// How many cameras libcamera sees on this machine (for tests that need one).
  static std::size_t cameras_present();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string id_;
  std::string model_;
};

}  // namespace timerig::drivers::camera
