#include "procedures/live_adapters/camera_latency_feed.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::procedures::live_adapters {

std::optional<double> software_trigger_rate(const drivers::camera::CameraSettings& settings) {
  if (settings.trigger && settings.trigger->source == drivers::camera::TriggerSource::software) {
    return settings.fps.value_or(20.0);
  }
  return std::nullopt;
}

CameraLatencyFeed::CameraLatencyFeed(drivers::camera::FrameSource& camera, Runtime& runtime,
                                     std::optional<double> software_trigger_hz, Sink sink)
    : runtime_(runtime), camera_(&camera), sink_(std::move(sink)), trigger_hz_(software_trigger_hz) {
  camera_->start();
  next_trigger_ = runtime.now();
  pump_ = runtime.add_pump([this](Duration max_wait) {
    if (running_) {
      pump(max_wait);
    }
  });
}

CameraLatencyFeed::~CameraLatencyFeed() {
  try {
    stop();
  } catch (const std::exception&) {
    // A camera that fails to stop while being torn down has nothing left to tell.
  }
}

void CameraLatencyFeed::stop() {
  if (running_) {
    running_ = false;
    camera_->stop();
  }
}

void CameraLatencyFeed::pump(Duration /*max_wait*/) {
  if (trigger_hz_ && !(runtime_.now() < next_trigger_)) {
    camera_->software_trigger();
    next_trigger_ += from_seconds(1.0 / *trigger_hz_);
    if (next_trigger_ < runtime_.now()) {
      next_trigger_ = runtime_.now();  // a stall skips the missed triggers instead of bursting them
    }
  }
  // The session pumps the camera's own I/O (before this pump: it was registered first).
  for (auto& frame : camera_->take_frames()) {
    ++frames_;
    FrameLatency f;
    f.frame_id = frame.id;
    f.arrival = frame.arrival;
    if (!frame.driver_stamp) {
      ++unstamped_;
      continue;
    }
    f.latency = frame.arrival - *frame.driver_stamp;
    frame.owner.reset();  // hand the buffer back to the backend before the sink runs
    sink_(f);
  }
}

}  // namespace timerig::procedures::live_adapters
