#include "procedures/trigger_sync/sim_triggered_camera.hpp"

#include <cmath>

#include "core/sim/wiring.hpp"

namespace timerig::trigger_sync {

SimCameraParams SimCameraParams::parse(const config::DeviceConfig& camera) {
  SimCameraParams p;
  p.model = camera.node.string_or("model", p.model);
  const auto mock = camera.mock();
  if (!mock) {
    return p;
  }
  if (const auto clock = mock->optional_child("clock")) {
    clock->expect_keys({"offset_s", "drift_ppm", "random_walk_ppm"});
    p.clock.offset_s = clock->number_or("offset_s", 0.0);
    p.clock.drift_ppm = clock->number_or("drift_ppm", 0.0, config::Range::between(-1000, 1000));
    p.clock.random_walk_ppm = clock->number_or("random_walk_ppm", 0.0, config::Range::non_negative());
  }
  p.exposure = from_microseconds(mock->number_or("exposure_us", 4000.0, config::Range::positive()));
  p.drop_prob = mock->number_or("drop_prob", 0.0, config::Range::probability());
  const double height = mock->number_or("height", 480.0, config::Range::positive());
  const double line_time_us = mock->number_or("line_time_us", 20.0, config::Range::non_negative());
  p.busy = p.exposure + from_microseconds(height * line_time_us);
  if (const auto trig = mock->optional_child("trigger")) {
    trig->expect_keys({"delay_us", "jitter_us", "latch_jitter_us"});
    p.trigger_delay = from_microseconds(trig->number_or("delay_us", 18.0, config::Range::non_negative()));
    p.trigger_jitter = from_microseconds(trig->number_or("jitter_us", 0.5, config::Range::non_negative()));
    p.latch_jitter = from_microseconds(trig->number_or("latch_jitter_us", 0.1, config::Range::non_negative()));
  }
  return p;
}

SimTriggeredCamera::SimTriggeredCamera(sim::SimWorld& world, SimCameraParams params, int trigger_channel)
    : world_(world),
      params_(std::move(params)),
      clock_(params_.clock, world.rng("camera.clock")),
      rng_(world.rng("camera.trigger")) {
  world.line(sim::rig_output_line(trigger_channel)).subscribe([this](SimTime when, double level) {
    const bool rising = level > 0.5 && last_level_ <= 0.5;
    last_level_ = level;
    if (rising) {
      on_trigger(when);
    }
  });
}

void SimTriggeredCamera::on_trigger(SimTime t) {
  if (busy_until_ && t < *busy_until_) {
    return;  // the sensor is still exposing or reading out: the trigger is lost
  }
  busy_until_ = t + params_.busy;
  const double delay_ns = std::max(0.0, static_cast<double>(params_.trigger_delay.count()) +
                                            rng_.normal(0.0, static_cast<double>(params_.trigger_jitter.count())));
  const SimTime start = t + Duration{std::llround(delay_ns)};
  TriggeredFrame f;
  f.frame_id = next_frame_id_++;
  f.trigger_latch = CameraTime::from_ns(
      clock_.local_ns(t) + std::llround(rng_.normal(0.0, static_cast<double>(params_.latch_jitter.count()))));
  f.exposure_start = CameraTime::from_ns(clock_.local_ns(start));
  const double transfer = rng_.uniform(static_cast<double>(params_.transfer_min.count()),
                                       static_cast<double>(params_.transfer_max.count()));
  const SimTime arrival = start + params_.exposure + Duration{std::llround(transfer)};
  const bool dropped = rng_.bernoulli(params_.drop_prob);
  truth_.push_back({t, start, !dropped});
  if (dropped) {
    return;
  }
  world_.scheduler().schedule_at(arrival, [this, f]() mutable {
    f.arrival = sim::to_host(world_.now());
    frames_.push_back(f);
  });
}

}  // namespace timerig::trigger_sync
