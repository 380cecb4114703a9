#include <catch2/catch.hpp>

#include <cmath>
#include <optional>
#include <vector>

#include "core/stats/latency_histogram.hpp"
#include "exchange_builder.hpp"
#include "rig/sync/px4_estimator.hpp"
#include "rig/sync/robust_estimator.hpp"
#include "rig/sync/trace_replay.hpp"
#include "spec_traces.hpp"

using namespace timerig;
using namespace timerig::rig;

namespace {

struct Run {
  ExchangeTrace trace;
  RobustEstimator estimator;
  ReplayResult result;
  explicit Run(const TraceParams& p, RobustConfig config = {})
      : trace(p), estimator(std::move(config)), result(replay(estimator, trace)) {}
};

}  // namespace

TEST_CASE("robust: on the specified link it converges within 30 s and keeps p99 error below 50 us") {
  for (const double drift : {50.0, -50.0}) {
    for (const std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
      const Run run(testing::spec_trace(drift, seed));
      INFO("drift " << drift << " ppm, seed " << seed);
      REQUIRE(run.result.first_converged_s);
      CHECK(*run.result.first_converged_s <= 31.0);  // the first exchange is at 1 s
      CHECK(run.result.abs_error_quantile_ns(0.99) < 50e3);
      // No spike reached a fit: the fastest of its burst was another exchange, or the delay test
      // refused it.
      for (std::size_t i = 0; i < run.trace.points().size(); ++i) {
        const TracePoint& tp = run.trace.points()[i];
        if (tp.up > milliseconds(10) || tp.down > milliseconds(10)) {
          CHECK_FALSE(run.result.points[i].used);
        }
      }
    }
  }
}

TEST_CASE("robust: its uncertainty covers its error (|error| <= 3 sigma for >= 99 % of the time)") {
  std::size_t n = 0;
  double covered = 0;
  for (const double drift : {50.0, -50.0, 13.0}) {
    for (const std::uint64_t seed : {11, 12, 13, 14, 15, 16, 17, 18}) {
      const Run run(testing::spec_trace(drift, seed));
      const std::size_t k = run.result.converged_count();
      n += k;
      covered += run.result.coverage(3) * static_cast<double>(k);
      INFO("drift " << drift << " ppm, seed " << seed);
      CHECK(run.result.coverage(3) >= 0.97);
    }
  }
  CHECK(covered / static_cast<double>(n) >= 0.99);
}

TEST_CASE("robust: a burst of 10x RTTs does not push the estimate out of its uncertainty band") {
  for (const std::uint64_t seed : {1, 2, 3}) {
    TraceParams p = testing::spec_trace(50, seed);
    p.bursts.push_back({.start = seconds(200), .length = seconds(60), .factor = 10});
    // And ten spikes in a row: ten exchanges with ~30 ms RTTs.
    p.bursts.push_back({.start = seconds(400), .length = seconds(10), .factor = 30});
    const Run run(p);
    INFO("seed " << seed);
    for (const ReplayPoint& rp : run.result.points) {
      if ((rp.t_s >= 200 && rp.t_s < 300) || (rp.t_s >= 400 && rp.t_s < 430)) {
        CHECK(std::abs(rp.error_ns) <= 3 * rp.sigma_ns);
        CHECK(std::abs(rp.error_ns) < 100e3);
      }
    }
    CHECK(run.result.abs_error_quantile_ns(0.99) < 50e3);
  }
}

TEST_CASE("robust: a rig reset is detected as a step and re-converged") {
  for (const std::uint64_t seed : {1, 2, 3, 4}) {
    TraceParams p = testing::spec_trace(-50, seed);
    p.resets.push_back(seconds(300));
    const Run run(p);
    INFO("seed " << seed);
    CHECK(run.estimator.steps_detected() == 1);
    // Nothing published as converged is wrong by the step: the exchanges before the step is
    // confirmed are flagged. (Those of the burst the reset fell in are published before their
    // burst's pick has reached the estimator, which then knows nothing of the reset: left out.)
    for (const ReplayPoint& rp : run.result.points) {
      if (rp.converged && !(rp.t_s >= 300 && rp.t_s < 300.05)) {
        CHECK(std::abs(rp.error_ns) < 200e3);
      }
    }
    std::optional<double> reconverged;
    for (const ReplayPoint& rp : run.result.points) {
      if (rp.t_s > 300 && rp.converged && !reconverged) {
        reconverged = rp.t_s;
      }
    }
    REQUIRE(reconverged);
    CHECK(*reconverged < 330);
    CHECK(run.result.abs_error_quantile_ns(0.99, *reconverged) < 50e3);
  }
}

TEST_CASE("robust: a lone offset outlier with a normal RTT is dropped, not taken for a step") {
  using testing::exchange_at;
  RobustEstimator est;
  const Duration offset = seconds(5);
  const Duration half = microseconds(500);
  // Queueing delay alike both ways: every sample is exact, whatever its RTT.
  auto jitter = [](int i) { return microseconds(37 * (i % 7)); };
  int i = 0;
  for (; i < 60; ++i) {
    est.add(exchange_at(HostTime{} + seconds(i), offset, half + jitter(i), half + jitter(i)));
  }
  REQUIRE(est.estimate(HostTime{} + seconds(i)).converged);
  CHECK_FALSE(est.add(exchange_at(HostTime{} + seconds(i), offset + milliseconds(3), half, half)));
  ++i;
  for (; i < 70; ++i) {
    CHECK(est.add(exchange_at(HostTime{} + seconds(i), offset, half + jitter(i), half + jitter(i))));
  }
  CHECK(est.steps_detected() == 0);
  const SyncEstimate e = est.estimate(HostTime{} + seconds(i));
  CHECK(std::abs(to_microseconds(e.model.offset_at(HostTime{} + seconds(i)) - offset)) < 1);
}

TEST_CASE("robust: random-walk frequency noise is tracked and stays inside the uncertainty") {
  std::size_t n = 0;
  double covered = 0;
  for (const std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    TraceParams p = testing::spec_trace(30, seed, seconds(1200));
    p.clock.random_walk_ppm = 0.03;  // the frequency wanders by up to ~1 ppm over the run
    const Run run(p);
    INFO("seed " << seed);
    CHECK(run.result.abs_error_quantile_ns(0.99, 60) < 50e3);
    n += run.result.converged_count();
    covered += run.result.coverage(3) * static_cast<double>(run.result.converged_count());
    // The published rate follows the wandering frequency, not the nominal drift, within what its
    // uncertainty (which counts the fit's lag behind the wander) says.
    const TracePoint& last = run.trace.points().back();
    const SyncEstimate e = run.estimator.estimate(last.exchange.t4);
    const double rate_error = std::abs(e.model.rate() - last.truth_rate);
    CHECK(rate_error * 1e6 < 1.0);
    CHECK(rate_error <= 4 * e.model.rate_sigma());
  }
  CHECK(covered / static_cast<double>(n) >= 0.98);
}

TEST_CASE("robust: converged is gated on uncertainty, which grows while exchanges stop") {
  const ExchangeTrace trace(testing::spec_trace(50, 9, seconds(200)));
  RobustEstimator est;
  for (const TracePoint& tp : trace.points()) {
    est.add(tp.exchange);
  }
  const HostTime last = trace.points().back().exchange.t4;
  const SyncEstimate now = est.estimate(last);
  REQUIRE(now.converged);
  CHECK(now.uncertainty <= microseconds(30));
  // An hour without exchanges: the drift's own uncertainty has grown the offset's past the gate.
  const SyncEstimate later = est.estimate(last + seconds(3600));
  CHECK(later.uncertainty > now.uncertainty);
  CHECK_FALSE(later.converged);
  CHECK(later.model.uncertainty_at(last + seconds(3600)) == later.uncertainty);
  // And the drift keeps being applied while extrapolating.
  CHECK(to_microseconds(later.model.offset_at(last + seconds(3600)) - now.model.offset_at(last)) ==
        Approx(50e-6 * 3600e6).epsilon(0.01));
}

TEST_CASE("robust: a noisier link takes longer to reach the same uncertainty") {
  TraceParams quiet = testing::spec_trace(50, 4);
  TraceParams noisy = quiet;
  noisy.link.jitter = microseconds(400);
  const Run a(quiet);
  const Run b(noisy);
  REQUIRE(a.result.first_converged_s);
  REQUIRE(b.result.first_converged_s);
  CHECK(*b.result.first_converged_s > *a.result.first_converged_s);
  CHECK(b.result.abs_error_quantile_ns(0.99) < 100e3);
}

TEST_CASE("robust: the declared path asymmetry is carried in the uncertainty") {
  TraceParams p = testing::spec_trace(50, 3);
  p.link.asymmetry = microseconds(100);  // 50 us of offset error no exchange can reveal
  RobustConfig declared;
  declared.asymmetry_sigma = microseconds(50);
  declared.converge_sigma = microseconds(80);
  const Run run(p, declared);
  CHECK(run.result.coverage(3) >= 0.99);
  CHECK(run.result.abs_error_quantile_ns(0.5) == Approx(50e3).margin(15e3));
}

TEST_CASE("robust: the same trace gives the same estimates, reset() starts afresh") {
  const TraceParams p = testing::spec_trace(-50, 21, seconds(120));
  const Run a(p);
  const Run b(p);
  REQUIRE(a.result.points.size() == b.result.points.size());
  for (std::size_t i = 0; i < a.result.points.size(); ++i) {
    CHECK(a.result.points[i].error_ns == b.result.points[i].error_ns);
    CHECK(a.result.points[i].sigma_ns == b.result.points[i].sigma_ns);
  }
  RobustEstimator est;
  const ExchangeTrace trace(p);
  const ReplayResult first = replay(est, trace);
  est.reset();
  CHECK(est.estimate(HostTime{}).empty);
  const ReplayResult second = replay(est, trace);
  CHECK(second.points.back().error_ns == first.points.back().error_ns);
}

TEST_CASE("robust: an exchange with an impossible RTT is rejected and does not become the minimum") {
  using testing::exchange_at;
  RobustEstimator est;
  const Duration half = microseconds(500);
  for (int i = 0; i < 20; ++i) {
    est.add(exchange_at(HostTime{} + seconds(i), Duration{0}, half, half));
  }
  SyncExchange broken = exchange_at(HostTime{} + seconds(20), Duration{0}, half, half);
  broken.t3 = broken.t2 + milliseconds(5);  // claims a turnaround longer than the whole round trip
  CHECK_FALSE(est.add(broken));
  CHECK(est.delay_filter().min_rtt() == milliseconds(1));
}

TEST_CASE("robust: on the same traces its p99 error is at least 3x below the PX4-style filter's") {
  for (const std::uint64_t seed : {31, 32}) {
    // One exchange a second, every one to both: the estimators themselves compared, not the schedule.
    TraceParams params = testing::spec_trace(seed % 2 == 0 ? 50 : -50, seed, seconds(1200));
    params.rate_hz = 1;
    params.burst = 1;
    const ExchangeTrace trace(params);
    RobustEstimator robust;
    Px4Estimator px4;
    const ReplayResult r = replay(robust, trace);
    const ReplayResult p = replay(px4, trace);
    INFO("seed " << seed);
    // Both converged from 600 s on; compare there.
    CHECK(r.abs_error_quantile_ns(0.99, 600) * 3 < p.abs_error_quantile_ns(0.99, 600));
  }
}

TEST_CASE("robust: a rig replaced by one at another frequency is re-acquired, not held to the old drift") {
  const ExchangeTrace before(testing::spec_trace(0, 1, seconds(200)));
  TraceParams swapped = testing::spec_trace(80, 2, seconds(400));
  swapped.start = seconds(201);
  swapped.clock.offset_s = -150;
  const ExchangeTrace after(swapped);
  RobustEstimator est;
  for (const TracePoint& tp : before.points()) {
    est.add(tp.exchange);
  }
  std::optional<double> reconverged;
  std::vector<double> errors;
  for (const TracePoint& tp : after.points()) {
    est.add(tp.exchange);
    const SyncEstimate e = est.estimate(tp.exchange.t4);
    const double error = static_cast<double>(e.model.offset_at(tp.exchange.t4).count()) - tp.truth_t4_ns;
    if (e.converged) {
      reconverged = reconverged.value_or(tp.exchange.t4.seconds());
      errors.push_back(std::abs(error));
      CHECK(std::abs(error) < 4 * static_cast<double>(e.uncertainty.count()));
    }
  }
  CHECK(est.steps_detected() + est.cold_restarts() >= 1);
  REQUIRE(reconverged);
  CHECK(*reconverged < 260);
  CHECK(stats::sample_quantile(errors, 0.99) < 50e3);
  CHECK(est.estimate(after.points().back().exchange.t4).model.rate_ppm() == Approx(80).margin(0.5));
}
