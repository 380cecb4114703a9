#include "drivers/pipeline/camera/camera_pipeline.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::drivers::pipeline {

std::optional<double> software_trigger_rate(const camera::CameraSettings& settings) {
  if (settings.trigger && settings.trigger->source == camera::TriggerSource::software) {
    return settings.fps.value_or(20.0);
  }
  return std::nullopt;
}

CameraPipeline::CameraPipeline(camera::FrameSource& camera, Runtime& runtime, std::optional<double> software_trigger_hz)
    : runtime_(runtime), camera_(&camera), trigger_hz_(software_trigger_hz) {}

CameraPipeline::~CameraPipeline() {
  try {
    stop();
  } catch (const std::exception&) {
    // A camera that fails to stop while being torn down has nothing left to tell.
  }
}

void CameraPipeline::start(HostTime until, Sink sink, const std::optional<LinkTraffic>& traffic) {
  if (traffic) {
    throw BadInput("load.mock traffic loads a simulated pipeline's link; the camera pipeline has none");
  }
  if (started_once_) {
    throw std::logic_error("the camera pipeline runs once per session");
  }
  started_once_ = true;
  sink_ = std::move(sink);
  until_ = until;
  camera_->start();
  running_ = true;
  next_trigger_ = runtime_.now();
  pump_ = runtime_.add_pump([this](Duration /*max_wait*/) {
    if (running_) {
      pump();
    }
  });
}

void CameraPipeline::stop() {
  if (running_) {
    running_ = false;
    camera_->stop();
  }
}

PipelineCounters CameraPipeline::counters() const {
  const auto c = camera_->counters();
  return {published_, c.failed + c.dropped, 0};
}

nlohmann::json CameraPipeline::stages() const {
  return nlohmann::json::array(
      {{{"name", "camera"}, {"distribution", "measured: host arrival - driver stamp of " + camera_->name()}}});
}

nlohmann::json CameraPipeline::details() const {
  const auto c = camera_->counters();
  nlohmann::json out = {{"name", camera_->name()}, {"model", camera_->model()}, {"frames", frames_},
                        {"unstamped", unstamped_}, {"delivered", c.delivered},  {"incomplete", c.incomplete},
                        {"failed", c.failed},      {"dropped", c.dropped}};
  if (trigger_hz_) {
    out["software_trigger_hz"] = *trigger_hz_;
  }
  return out;
}

std::string CameraPipeline::summary() const {
  return fmt::format("camera {}: {} frame(s), {} without a driver stamp", camera_->name(), frames_, unstamped_);
}

void CameraPipeline::pump() {
  if (trigger_hz_ && !(runtime_.now() < next_trigger_)) {
    camera_->software_trigger();
    next_trigger_ += from_seconds(1.0 / *trigger_hz_);
    if (next_trigger_ < runtime_.now()) {
      next_trigger_ = runtime_.now();  // a stall skips the missed triggers instead of bursting them
    }
  }
  // The session pumps the camera's own I/O (before this pump: it was registered first).
  for (auto& frame : camera_->take_frames()) {
    if (!(frame.driver_stamp.value_or(frame.arrival) < until_)) {
      continue;  // measured after the run: not one of its frames
    }
    ++frames_;
    if (!frame.driver_stamp) {
      ++unstamped_;
      continue;
    }
    const Delivery d{*frame.driver_stamp, frame.arrival};
    frame.owner.reset();  // hand the buffer back to the backend before the sink runs
    ++published_;
    sink_(d);
  }
}

}  // namespace timerig::drivers::pipeline
