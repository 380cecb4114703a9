#pragma once
// libcamera behind FrameSource.
//
// Configuration: the stream role follows `pixel_format` (Raw for Bayer and grey sensor formats,
// VideoRecording for YUV and MJPEG, VideoRecording when the bench names none), the stream's pixel
// format and size are set from the bench and validated; a camera that cannot deliver the format is
// refused listing what its stream offers, and what it chose is read back into settings().
//
// Stamps: the driver stamp is the request's SensorTimestamp, whose clock is established in
// libcamera_stamps.hpp (CLOCK_MONOTONIC in libcamera 0.0.3, a driver-defined instant: labelled
// unknown). Exposure and gain come from the ExposureTime and AnalogueGain metadata.
//
// Life cycle: buffers are mapped once; the mappings belong to a block shared with the frames, so a
// frame may outlive the camera. A finished frame's request is reused (Request::reuse) and queued
// again on the next pump() after the last copy of the frame is released; start() reuses and queues
// every request no frame holds (stop() cancelled them), so the camera restarts any number of
// times. Every queueRequest result is checked. Sequence gaps count as dropped frames. Controls are
// applied to every request queued after they are set.

#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/time/clock.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/libcamera/libcamera_options.hpp"

namespace timerig::drivers::camera {

class LibcameraCamera final : public FrameSource {
 public:
  LibcameraCamera(LibcameraOptions options, const HostClock& clock);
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
  [[nodiscard]] std::optional<StreamSettings> settings() const override;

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
