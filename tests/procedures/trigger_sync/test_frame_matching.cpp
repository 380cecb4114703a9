#include <catch2/catch.hpp>

#include "core/errors.hpp"
#include "core/sim/rng.hpp"
#include "procedures/trigger_sync/camera_clock_fit.hpp"
#include "procedures/trigger_sync/frame_matching.hpp"

using namespace timerig;
using namespace timerig::trigger_sync;

namespace {
std::vector<TriggerFired> triggers_every(Duration period, std::size_t n) {
  std::vector<TriggerFired> t;
  for (std::size_t k = 0; k < n; ++k) {
    t.push_back({static_cast<std::uint32_t>(k + 1),
                 HostTime::from_ns(0) + seconds(1) + period * static_cast<std::int64_t>(k), microseconds(1)});
  }
  return t;
}
TriggeredFrame frame(std::uint64_t id, const TriggerFired& t, Duration latency) {
  return {id, CameraTime::from_ns(t.fired.ns()), std::nullopt, t.fired + latency};
}
}  // namespace

TEST_CASE("frames are matched to triggers through drops and ignored triggers") {
  const auto trig = triggers_every(milliseconds(50), 10);
  std::vector<TriggeredFrame> frames;
  // Trigger 0..9. Frame for trigger 3 lost in transport (its id 4 never arrives). Trigger 6 was
  // ignored by the camera (busy): no id consumed, so ids after it no longer follow the triggers.
  std::uint64_t id = 1;
  for (std::size_t k = 0; k < 10; ++k) {
    if (k == 6) {
      continue;
    }
    const auto f = frame(id++, trig[k], milliseconds(30));  // latency longer than half a period
    if (k != 3) {
      frames.push_back(f);
    }
  }
  const auto m = match_frames(trig, frames, MatchOptions{.max_latency = milliseconds(45)});
  REQUIRE(m.matches.size() == 8);
  std::vector<std::size_t> matched;
  for (const auto& x : m.matches) {
    matched.push_back(x.trigger);
  }
  CHECK(matched == std::vector<std::size_t>{0, 1, 2, 4, 5, 7, 8, 9});
  CHECK(m.triggers_without_frame == 2);
  CHECK(m.frames_without_trigger == 0);
  CHECK(m.resyncs == 1);  // at the ignored trigger, the ids said 6 but arrival said 7
}

TEST_CASE("GigE Vision frame ids wrap 65535 -> 1") {
  MatchOptions o{.max_latency = milliseconds(40), .id_modulus = 65536, .id_skips_zero = true};
  CHECK(id_step(65534, 65535, o) == 1);
  CHECK(id_step(65535, 1, o) == 1);
  CHECK(id_step(65534, 2, o) == 3);
  const auto trig = triggers_every(milliseconds(50), 4);
  std::vector<TriggeredFrame> frames = {frame(65534, trig[0], milliseconds(10)),
                                        frame(65535, trig[1], milliseconds(10)), frame(2, trig[3], milliseconds(10))};
  const auto m = match_frames(trig, frames, o);
  REQUIRE(m.matches.size() == 3);
  CHECK(m.matches[2].trigger == 3);
  CHECK(m.resyncs == 0);
  CHECK(m.triggers_without_frame == 1);
}

TEST_CASE("a frame no trigger explains is counted, not matched") {
  const auto trig = triggers_every(milliseconds(50), 3);
  std::vector<TriggeredFrame> frames = {frame(1, trig[0], milliseconds(10))};
  frames.push_back({2, CameraTime{}, std::nullopt, trig[0].fired + milliseconds(25)});  // between triggers
  frames.push_back(frame(3, trig[1], milliseconds(10)));
  const auto m = match_frames(trig, frames, MatchOptions{.max_latency = milliseconds(12)});
  CHECK(m.matches.size() == 2);
  CHECK(m.frames_without_trigger == 1);
}

TEST_CASE("the camera clock fit recovers offset and drift and flags outliers") {
  std::vector<StampPair> pairs;
  const double drift = 37e-6;
  sim::Rng rng(5);
  for (int k = 0; k < 400; ++k) {
    const auto host = HostTime::from_ns(5000000000LL + k * 50000000LL);
    const double cam = 777e9 + static_cast<double>(host.ns()) * (1 + drift) + rng.normal(0, 300);
    pairs.push_back({host, CameraTime::from_ns(std::llround(cam)), microseconds(1)});
  }
  pairs[100].camera += microseconds(80);  // a frame stamped late by the camera firmware
  pairs[300].camera -= microseconds(50);
  const auto fit = fit_camera_clock(pairs);
  CHECK(fit.outliers == 2);
  CHECK(fit.outlier[100]);
  CHECK(fit.outlier[300]);
  CHECK(fit.drift_ppm == Approx(37.0).margin(0.01));
  const double truth_offset = 777e9 + static_cast<double>(fit.reference.ns()) * drift;
  CHECK(std::abs(fit.offset_ns - truth_offset) < 100.0);
  CHECK(fit.residual_rms_ns == Approx(300).epsilon(0.15));
  CHECK(fit.model.convert(pairs[5].canonical).ns() == Approx(static_cast<double>(pairs[5].camera.ns())).margin(2000));
  CHECK_THROWS_AS(fit_camera_clock({pairs[0], pairs[1]}), BadInput);
}
