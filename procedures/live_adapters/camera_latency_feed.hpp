#pragma once
// The bench camera as a live adapter on a real bench: every frame's latency is its host arrival
// minus its canonical driver stamp (the kernel's or the transport's stamp moved onto the host
// clock), published at its arrival. The camera is opened through the camera factory (v4l2, aravis,
// libcamera) and pumped by the RealRuntime while the procedure waits; under `trigger: software`
// the feed triggers it at the camera's `fps` (20 Hz when not given).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/camera/frame_source.hpp"

namespace timerig::live {

struct FrameLatency {
  std::uint64_t frame_id = 0;
  HostTime arrival;  ///< t_publish
  Duration latency;  ///< arrival - driver stamp
};

class CameraLatencyFeed {
 public:
  using Sink = std::function<void(const FrameLatency&)>;

  /// Opens and starts the bench's camera; frames reach `sink` from inside the runtime's waits.
  /// Throws BadInput for a bench without a camera (or a mock one), DeviceError when it cannot open.
  CameraLatencyFeed(const config::Bench& bench, RealRuntime& runtime, Sink sink);
  ~CameraLatencyFeed();
  CameraLatencyFeed(const CameraLatencyFeed&) = delete;
  CameraLatencyFeed& operator=(const CameraLatencyFeed&) = delete;

  /// Stops the camera; frames after this are not delivered.
  void stop();

  [[nodiscard]] std::string name() const { return camera_->name(); }
  [[nodiscard]] std::string model() const { return camera_->model(); }
  [[nodiscard]] std::uint64_t frames() const { return frames_; }
  /// Frames without a driver stamp: they count for staleness only, never in the latency.
  [[nodiscard]] std::uint64_t unstamped() const { return unstamped_; }
  [[nodiscard]] drivers::camera::FrameCounters counters() const { return camera_->counters(); }
  [[nodiscard]] std::optional<double> software_trigger_hz() const { return trigger_hz_; }

 private:
  void pump(Duration max_wait);

  RealRuntime& runtime_;
  std::unique_ptr<drivers::camera::FrameSource> camera_;
  Sink sink_;
  std::optional<double> trigger_hz_;
  HostTime next_trigger_;
  bool running_ = true;
  std::uint64_t frames_ = 0;
  std::uint64_t unstamped_ = 0;
  RealRuntime::PumpRegistration pump_;  // declared last: removed before anything it touches
};

}  // namespace timerig::live
