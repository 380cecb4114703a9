#include "procedures/live_adapters/camera_latency_feed.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/camera/camera_factory.hpp"

namespace timerig::live {

CameraLatencyFeed::CameraLatencyFeed(const config::Bench& bench, RealRuntime& runtime, Sink sink)
    : runtime_(runtime), sink_(std::move(sink)) {
  if (!bench.has("camera")) {
    throw BadInput(bench.file() + ": the bench has no camera: section to take frame latencies from");
  }
  const auto& section = bench.device("camera");
  if (config::is_simulated_driver(section.driver)) {
    section.node.fail("driver", "a real camera driver (v4l2, aravis, libcamera) on a bench with real devices");
  }
  camera_ = drivers::camera::make_frame_source(bench, runtime);
  if (section.node.string_or("trigger", "free_run") == "software") {
    trigger_hz_ = section.node.number_or("fps", 20.0, config::Range::positive());
  }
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

void CameraLatencyFeed::pump(Duration max_wait) {
  if (trigger_hz_ && !(runtime_.now() < next_trigger_)) {
    camera_->software_trigger();
    next_trigger_ += from_seconds(1.0 / *trigger_hz_);
    if (next_trigger_ < runtime_.now()) {
      next_trigger_ = runtime_.now();  // a stall skips the missed triggers instead of bursting them
    }
  }
  camera_->pump(max_wait);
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

}  // namespace timerig::live
