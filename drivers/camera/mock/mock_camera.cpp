#include "drivers/camera/mock/mock_camera.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/camera/mock/mock_sensor.hpp"

namespace timerig::drivers::camera {

MockCamera::MockCamera(MockCameraParams params, sim::SimWorld& world)
    : params_(std::move(params)),
      world_(world),
      led_(params_.led_line.empty() ? nullptr : &world.line(params_.led_line)),
      phase_rng_(world.rng("camera.phase")),
      pipeline_rng_(world.rng("camera.pipeline")),
      drop_rng_(world.rng("camera.drop")),
      trigger_rng_(world.rng("camera.trigger")),
      noise_rng_(world.rng("camera.noise").next_u64()),
      encoder_(params_.pixel_format, {params_.jpeg_quality, params_.jpeg_restart_interval}),
      clock_({params_.clock_offset_s, params_.clock_drift_ppm, params_.clock_random_walk_ppm},
             world.rng("camera.clock")) {
  if (!params_.trigger_line.empty()) {
    std::weak_ptr<bool> alive = alive_;
    world.line(params_.trigger_line).subscribe([this, alive](SimTime when, double level) {
      if (alive.expired()) {
        return;
      }
      const bool rising = level > 0.5 && trigger_level_ <= 0.5;
      const bool falling = level <= 0.5 && trigger_level_ > 0.5;
      trigger_level_ = level;
      const bool edge = activation_ == TriggerActivation::rising_edge ? rising : falling;
      if (edge && running_ && mode_ == TriggerMode::line) {
        trigger_exposure(when);
      }
    });
  }
}

MockCamera::~MockCamera() { *alive_ = false; }

void MockCamera::start() {
  if (running_) {
    return;
  }
  running_ = true;
  ++generation_;
  drops_.restart();
  if (mode_ == TriggerMode::free_run) {
    // The frame clock runs at an arbitrary phase against everything else in the world.
    schedule_free_run(world_.now() + from_seconds(phase_rng_.uniform(0.0, to_seconds(period()))));
  }
}

void MockCamera::stop() {
  running_ = false;
  ++generation_;
}

void MockCamera::schedule_free_run(SimTime start) {
  const std::uint64_t gen = generation_;
  std::weak_ptr<bool> alive = alive_;
  world_.scheduler().schedule_at(start, [this, alive, gen, start] {
    if (alive.expired() || gen != generation_ || !running_ || mode_ != TriggerMode::free_run) {
      return;
    }
    begin_exposure(start);
    schedule_free_run(start + period());
  });
}

void MockCamera::trigger_exposure(SimTime t) {
  const double delay_ns =
      std::max(0.0, static_cast<double>(params_.trigger_delay.count()) +
                        trigger_rng_.normal(0.0, static_cast<double>(params_.trigger_jitter.count())));
  const SimTime start = t + Duration{std::llround(delay_ns)};
  if (busy_until_ && start < *busy_until_) {
    return;  // the sensor is still exposing or reading out: the trigger is lost, as on real sensors
  }
  const auto latch = CameraTime::from_ns(
      clock_.local_ns(t) + std::llround(trigger_rng_.normal(0.0, static_cast<double>(params_.latch_jitter.count()))));
  begin_exposure(start, latch);
}

void MockCamera::begin_exposure(SimTime start, std::optional<CameraTime> latch) {
  if (busy_until_ && start < *busy_until_) {
    return;  // a trigger while the sensor is still exposing or reading out is ignored, as sensors do
  }
  busy_until_ = start + readout_span();
  const std::uint64_t index = next_index_++;
  const Duration exposure = params_.exposure;
  std::weak_ptr<bool> alive = alive_;
  world_.scheduler().schedule_at(start + readout_span(), [this, alive, index, start, exposure, latch] {
    if (!alive.expired()) {
      finish_readout(index, start, exposure, latch);
    }
  });
}

void MockCamera::finish_readout(std::uint64_t index, SimTime start, Duration exposure,
                                std::optional<CameraTime> latch) {
  const SimTime end = start + params_.line_time * (params_.height - 1) + exposure;
  MockFrameTruth truth;
  truth.id = index;
  truth.start_of_exposure = start;
  truth.end_of_readout = end;
  truth.measure =
      start + Duration{static_cast<std::int64_t>(params_.line_time.count() * (params_.height - 1) / 2)} + exposure / 2;
  Duration pipeline{0};
  for (const auto& stage : params_.pipeline) {
    pipeline += stage.latency->sample(pipeline_rng_);
  }
  truth.arrival = end + pipeline;
  truth.dropped = drop_rng_.bernoulli(params_.drop_prob);
  truth_.push_back(truth);
  if (truth.dropped || !running_) {
    return;
  }

  sim::SimLine* led = led_;
  const cv::Mat light = render_light(
      params_, led != nullptr ? LightIntegral([led](SimTime a, SimTime b) { return led->integral(a, b); }) : nullptr,
      start, exposure, gain_, noise_rng_);
  const cv::Mat seen = roi_ ? light(cv::Rect(roi_->x, roi_->y, roi_->width, roi_->height)).clone() : light;
  auto pixels = std::make_shared<std::vector<std::uint8_t>>();
  Frame frame;
  frame.id = index;
  frame.raw_id = index % 65535 + 1;  // a 16-bit block id that skips 0, as GigE Vision counts
  frame.stride = static_cast<int>(encoder_.encode(seen, *pixels));
  frame.width = seen.cols;
  frame.height = seen.rows;
  frame.format = params_.pixel_format;
  frame.bit_depth = encoder_.bit_depth();
  frame.data = pixels->data();
  frame.size = pixels->size();
  frame.owner = pixels;
  frame.stamp_meaning = params_.stamp;
  const SimTime stamped = (params_.stamp == StampMeaning::start_of_exposure ? start : end) + params_.stamp_offset;
  frame.driver_stamp = sim::to_host(stamped);
  frame.camera_stamp = CameraTime::from_ns(clock_.local_ns(start));
  frame.trigger_latch = latch;
  frame.exposure = exposure;
  frame.gain = gain_;

  std::weak_ptr<bool> alive = alive_;
  world_.scheduler().schedule_at(truth.arrival, [this, alive, frame]() mutable {
    if (alive.expired() || !running_) {
      return;
    }
    frame.arrival = sim::to_host(world_.now());
    counters_.dropped += drops_.add(frame.id);
    queue_.push_back(std::move(frame));
    ++counters_.delivered;
  });
}

std::vector<Frame> MockCamera::take_frames() {
  std::vector<Frame> out(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
  queue_.clear();
  return out;
}

void MockCamera::set_exposure(Duration exposure) {
  if (exposure <= Duration{0} || exposure >= period()) {
    throw DeviceError(fmt::format("mock camera: exposure {} us outside (0, frame period)", to_microseconds(exposure)));
  }
  params_.exposure = exposure;
}

void MockCamera::set_gain(double gain) {
  if (gain <= 0) {
    throw DeviceError("mock camera: gain must be > 0");
  }
  gain_ = gain;
}

void MockCamera::set_frame_rate(double fps) {
  if (!(fps > 0) || from_seconds(1.0 / fps) <= params_.exposure) {
    throw DeviceError(fmt::format("mock camera: {} fps leaves no room for the exposure", fps));
  }
  params_.fps = fps;
}

void MockCamera::set_trigger_mode(TriggerMode mode) {
  if (mode == TriggerMode::line && params_.trigger_line.empty()) {
    throw DeviceError("mock camera: line trigger needs a trigger input (the bench's `trigger:` section)");
  }
  mode_ = mode;
  if (running_) {
    ++generation_;
    if (mode_ == TriggerMode::free_run) {
      schedule_free_run(world_.now());
    }
  }
}

void MockCamera::software_trigger() {
  if (mode_ != TriggerMode::software) {
    throw DeviceError("mock camera: software_trigger() outside software trigger mode");
  }
  if (running_) {
    trigger_exposure(world_.now());
  }
}

std::vector<TriggerSource> MockCamera::trigger_sources() const {
  if (params_.trigger_line.empty()) {
    return {TriggerSource::software};
  }
  return {TriggerSource::software, TriggerSource::line0};
}

void MockCamera::set_trigger_input(const TriggerInput& input) {
  if (input.source == TriggerSource::software) {
    set_trigger_mode(TriggerMode::software);
    return;
  }
  if (input.source != TriggerSource::line0) {
    throw DeviceError("mock camera: one trigger input only (line0, the wire of the bench's `trigger:` output)");
  }
  activation_ = input.activation;
  set_trigger_mode(TriggerMode::line);
}

void MockCamera::set_roi(const Roi& roi) {
  if (roi.x < 0 || roi.y < 0 || roi.width <= 0 || roi.height <= 0 || roi.x + roi.width > params_.width ||
      roi.y + roi.height > params_.height) {
    throw DeviceError(fmt::format("mock camera: ROI {}x{}+{}+{} outside the {}x{} sensor", roi.width, roi.height, roi.x,
                                  roi.y, params_.width, params_.height));
  }
  if (const auto problem = dimension_problem(params_.pixel_format, roi.width, roi.height)) {
    throw DeviceError("mock camera: ROI: " + *problem);
  }
  if (is_bayer(params_.pixel_format) && (roi.x % 2 != 0 || roi.y % 2 != 0)) {
    throw DeviceError("mock camera: a Bayer ROI starts on an even column and row (its colour order would change)");
  }
  roi_ = roi;
}

Duration MockCamera::truth_stamp_to_measure() const {
  const Duration measure_from_start =
      Duration{static_cast<std::int64_t>(params_.line_time.count() * (params_.height - 1) / 2)} + params_.exposure / 2;
  const Duration stamp_from_start =
      (params_.stamp == StampMeaning::start_of_exposure ? Duration{0} : readout_span()) + params_.stamp_offset;
  return measure_from_start - stamp_from_start;
}

Duration MockCamera::truth_measure_to_readout_end() const {
  const Duration measure_from_start =
      Duration{static_cast<std::int64_t>(params_.line_time.count() * (params_.height - 1) / 2)} + params_.exposure / 2;
  return readout_span() - measure_from_start;
}

}  // namespace timerig::drivers::camera
