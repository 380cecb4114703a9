#pragma once
// The bench camera as a live adapter on a real bench: every frame's latency is its host arrival
// minus its canonical driver stamp (the kernel's or the transport's stamp moved onto the host
// clock), published at its arrival. The camera is the session's (whose I/O the session pumps while
// the procedure waits); the feed takes its frames from a pump of its own, and under a software
// trigger triggers it at `software_trigger_hz`.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/runtime/runtime.hpp"
#include "drivers/camera/camera_registry.hpp"
#include "drivers/camera/frame_source.hpp"

namespace timerig::procedures::live_adapters {

struct FrameLatency {
  std::uint64_t frame_id = 0;
  HostTime arrival;  ///< t_publish
  Duration latency;  ///< arrival - driver stamp
};

/// Under `trigger: software` a live adapter triggers the camera at its `fps` (20 Hz when not given).
std::optional<double> software_trigger_rate(const drivers::camera::CameraSettings& settings);

class CameraLatencyFeed {
 public:
  using Sink = std::function<void(const FrameLatency&)>;

  /// Starts `camera`; frames reach `sink` from inside the runtime's waits. With
  /// `software_trigger_hz` the feed fires the camera's software trigger at that rate.
  CameraLatencyFeed(drivers::camera::FrameSource& camera, Runtime& runtime, std::optional<double> software_trigger_hz,
                    Sink sink);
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

  Runtime& runtime_;
  drivers::camera::FrameSource* camera_;
  Sink sink_;
  std::optional<double> trigger_hz_;
  HostTime next_trigger_;
  bool running_ = true;
  std::uint64_t frames_ = 0;
  std::uint64_t unstamped_ = 0;
  Runtime::PumpRegistration pump_;  // declared last: removed before anything it touches
};

}  // namespace timerig::procedures::live_adapters
