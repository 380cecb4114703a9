#include <catch2/catch.hpp>

#include <cmath>

#include "exchange_builder.hpp"
#include "rig/sync/lowpass_estimator.hpp"
#include "rig/sync/px4_estimator.hpp"
#include "rig/sync/trace_replay.hpp"
#include "spec_traces.hpp"

using namespace timerig;
using namespace timerig::rig;
using timerig::rig::testing::exchange_at;

namespace {
const Duration kSymmetric = microseconds(500);

double offset_error_us(const ClockSyncEstimator& e, HostTime at, Duration truth) {
  return to_microseconds(e.estimate(at).model.offset_at(at) - truth);
}
}  // namespace

TEST_CASE("low pass: a constant offset over a symmetric link is found exactly") {
  LowPassEstimator lp;
  const Duration offset = seconds(-42) + microseconds(17);
  for (int i = 0; i < 40; ++i) {
    CHECK(lp.add(exchange_at(HostTime{} + seconds(i), offset, kSymmetric, kSymmetric)));
  }
  const HostTime t = HostTime{} + seconds(40);
  CHECK(std::abs(offset_error_us(lp, t, offset)) < 0.01);
  CHECK(lp.estimate(t).converged);
}

TEST_CASE("low pass: a drifting clock is followed with the lag of a first-order filter") {
  // Steady state of x += g (y - x) on a ramp of slope r per step: lag = r (1 - g) / g.
  LowPassEstimator lp({.gain = 0.1, .converge_samples = 30});
  const double drift = 50e-6;
  HostTime t;
  for (int i = 0; i < 300; ++i) {
    t = HostTime{} + seconds(i);
    lp.add(exchange_at(t, from_seconds(drift * t.seconds()), kSymmetric, kSymmetric));
  }
  const double truth_at_last_sample_us = drift * t.seconds() * 1e6;
  const double estimate_us = to_microseconds(lp.estimate(t).model.offset_at(t));
  CHECK(truth_at_last_sample_us - estimate_us == Approx(50.0 * 0.9 / 0.1).epsilon(0.02));
  CHECK(lp.estimate(t).model.rate() == 0.0);
}

TEST_CASE("low pass: converged after its fixed count, and spikes are not rejected") {
  LowPassEstimator lp({.gain = 0.1, .converge_samples = 30});
  for (int i = 0; i < 29; ++i) {
    lp.add(exchange_at(HostTime{} + seconds(i), Duration{0}, kSymmetric, kSymmetric));
  }
  CHECK_FALSE(lp.estimate(HostTime{} + seconds(29)).converged);
  // A 40 ms spike on the way up is taken at face value: half of it, times the gain.
  CHECK(lp.add(exchange_at(HostTime{} + seconds(29), Duration{0}, kSymmetric + milliseconds(40), kSymmetric)));
  const SyncEstimate e = lp.estimate(HostTime{} + seconds(30));
  CHECK(e.converged);
  CHECK(to_microseconds(e.model.offset_at(HostTime{} + seconds(30))) == Approx(0.1 * 20000).epsilon(0.001));
}

TEST_CASE("px4: converged exactly at 500 accepted samples, whatever the data say") {
  Px4Estimator px4;
  int i = 0;
  for (; i < 499; ++i) {
    px4.add(exchange_at(HostTime{} + seconds(i), seconds(3), kSymmetric, kSymmetric));
  }
  CHECK(px4.sequence() == 499);
  CHECK_FALSE(px4.estimate(HostTime{} + seconds(i)).converged);
  CHECK(std::abs(offset_error_us(px4, HostTime{} + seconds(i), seconds(3))) < 0.01);  // long since exact
  px4.add(exchange_at(HostTime{} + seconds(i), seconds(3), kSymmetric, kSymmetric));
  CHECK(px4.estimate(HostTime{} + seconds(i + 1)).converged);
}

TEST_CASE("px4: the RTT gate drops exchanges of 10 ms or more without counting them") {
  Px4Estimator px4;
  CHECK(px4.add(exchange_at(HostTime{}, Duration{0}, milliseconds(4), milliseconds(4))));
  CHECK_FALSE(px4.add(exchange_at(HostTime{} + seconds(1), Duration{0}, milliseconds(5), milliseconds(5))));
  CHECK_FALSE(px4.add(exchange_at(HostTime{} + seconds(2), Duration{0}, milliseconds(30), kSymmetric)));
  CHECK(px4.add(exchange_at(HostTime{} + seconds(3), Duration{0}, milliseconds(5), milliseconds(5) - microseconds(1))));
  CHECK(px4.sequence() == 2);
}

TEST_CASE("px4: after convergence, a jump is dropped five times and resets the filter on the sixth") {
  Px4Estimator px4;
  int i = 0;
  for (; i < 500; ++i) {
    px4.add(exchange_at(HostTime{} + seconds(i), seconds(10), kSymmetric, kSymmetric));
  }
  REQUIRE(px4.estimate(HostTime{} + seconds(i)).converged);
  // The rig restarts: its clock now reads host - 499 s.
  const Duration jumped = seconds(-499);
  for (int k = 0; k < 5; ++k, ++i) {
    CHECK_FALSE(px4.add(exchange_at(HostTime{} + seconds(i), jumped, kSymmetric, kSymmetric)));
    CHECK(px4.estimate(HostTime{} + seconds(i)).converged);
  }
  CHECK_FALSE(px4.add(exchange_at(HostTime{} + seconds(i), jumped, kSymmetric, kSymmetric)));
  CHECK(px4.jump_resets() == 1);
  CHECK(px4.sequence() == 0);
  ++i;
  CHECK(px4.add(exchange_at(HostTime{} + seconds(i), jumped, kSymmetric, kSymmetric)));
  CHECK(std::abs(offset_error_us(px4, HostTime{} + seconds(i), jumped)) < 1.0);
  CHECK_FALSE(px4.estimate(HostTime{} + seconds(i)).converged);
}

TEST_CASE("px4: a deviation below 100 ms after convergence is filtered, not counted") {
  Px4Estimator px4;
  int i = 0;
  for (; i < 500; ++i) {
    px4.add(exchange_at(HostTime{} + seconds(i), Duration{0}, kSymmetric, kSymmetric));
  }
  for (int k = 0; k < 10; ++k, ++i) {
    CHECK(px4.add(exchange_at(HostTime{} + seconds(i), milliseconds(90), kSymmetric, kSymmetric)));
  }
  CHECK(px4.jump_resets() == 0);
  // Ten samples at the final gain 0.003 move the level by a few percent of the jump.
  const double moved_us =
      to_microseconds(px4.estimate(HostTime{} + seconds(i)).model.offset_at(HostTime{} + seconds(i)));
  CHECK(moved_us > 0.01 * 90000);
  CHECK(moved_us < 0.1 * 90000);
}

TEST_CASE("px4: on the specified link its trend follows the drift, slowly") {
  TraceParams params = testing::spec_trace(50, 5, seconds(1500));
  params.rate_hz = 1;  // as PX4 runs it: one exchange a second, every one to the filter
  params.burst = 1;
  const ExchangeTrace trace(params);
  Px4Estimator px4;
  const ReplayResult r = replay(px4, trace);
  REQUIRE(r.first_converged_s);
  CHECK(*r.first_converged_s > 500);  // 500 accepted samples at 1 Hz with 3 % dropped
  const SyncEstimate e = px4.estimate(trace.points().back().exchange.t4);
  CHECK(e.model.rate_ppm() == Approx(50).margin(5));
  // Far worse than the 50 us the robust estimator is held to, as the benchmark shows.
  CHECK(r.abs_error_quantile_ns(0.99, 1000) < 1e6);
}
