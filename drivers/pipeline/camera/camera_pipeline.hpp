#pragma once
// The bench camera as a message pipeline on a real bench: every frame's latency is its host
// arrival minus its canonical driver stamp (the kernel's or the transport's stamp moved onto the
// host clock), published at its arrival. The camera is the session's (whose I/O the session pumps
// while the procedure waits); the pipeline takes its frames from a pump of its own, and under a
// software trigger triggers it at `software_trigger_hz`.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/runtime/runtime.hpp"
#include "drivers/camera/camera_registry.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/pipeline/message_pipeline.hpp"

namespace timerig::drivers::pipeline {

/// Under `trigger: software` the pipeline triggers the camera at its `fps` (20 Hz when not given).
std::optional<double> software_trigger_rate(const camera::CameraSettings& settings);

class CameraPipeline final : public MessagePipeline {
 public:
  /// Frames of `camera` (started by start()) reach the sink from inside the runtime's waits. With
  /// `software_trigger_hz` the pipeline fires the camera's software trigger at that rate.
  CameraPipeline(camera::FrameSource& camera, Runtime& runtime, std::optional<double> software_trigger_hz);
  ~CameraPipeline() override;
  CameraPipeline(const CameraPipeline&) = delete;
  CameraPipeline& operator=(const CameraPipeline&) = delete;

  [[nodiscard]] std::string source() const override { return "camera"; }
  [[nodiscard]] std::string camera_model() const override { return camera_->model(); }
  [[nodiscard]] double rate_hz() const override { return 0.0; }
  /// Starts the camera; frames stamped from `until` on are not published. A real camera has no
  /// simulated link: `traffic` must be empty.
  void start(HostTime until, Sink sink, const std::optional<LinkTraffic>& traffic) override;
  /// Stops the camera; frames after this are not delivered.
  void stop() override;
  /// Exposure, readout and transfer of a frame stamped just before the end.
  [[nodiscard]] Duration in_flight_grace() const override { return milliseconds(500); }
  /// Published frames; lost are the buffers that failed and the frames the device counted but never delivered.
  [[nodiscard]] PipelineCounters counters() const override;
  [[nodiscard]] nlohmann::json stages() const override;
  /// {name, model, frames, unstamped, delivered, incomplete, failed, dropped, software_trigger_hz}
  [[nodiscard]] nlohmann::json details() const override;
  [[nodiscard]] std::string summary() const override;

 private:
  void pump();

  Runtime& runtime_;
  camera::FrameSource* camera_;
  Sink sink_;
  std::optional<double> trigger_hz_;
  HostTime until_;
  HostTime next_trigger_;
  bool running_ = false;
  bool started_once_ = false;
  std::uint64_t frames_ = 0;
  std::uint64_t published_ = 0;
  /// Frames without a driver stamp: they have no latency to publish.
  std::uint64_t unstamped_ = 0;
  Runtime::PumpRegistration pump_;  // declared last: removed before anything it touches
};

}  // namespace timerig::drivers::pipeline
