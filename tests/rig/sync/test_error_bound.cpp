#include <catch2/catch.hpp>

#include <cmath>

#include "exchange_builder.hpp"
#include "rig/sync/error_bound.hpp"
#include "rig/sync/exchange_trace.hpp"
#include "rig/sync/robust_estimator.hpp"
#include "rig/sync/trace_replay.hpp"

using namespace timerig;
using namespace timerig::rig;
using testing::exchange_at;

namespace {
SyncEstimate exact(Duration offset, double rate_sigma = 0) {
  SyncEstimate e;
  e.empty = false;
  e.model =
      ClockModel<domain::Host, domain::Rig>(HostTime{}, RigTime::from_epoch(offset), 0.0, Duration{0}, rate_sigma);
  return e;
}
}  // namespace

TEST_CASE("the error bound is half the fastest round trip plus the estimate's distance from its sample") {
  SyncErrorBound b({.horizon = seconds(64), .rate_sigmas = 6, .resolution = Duration{0}});
  const Duration offset = seconds(7);
  // All of a 600 us round trip on the way up: the sample is 300 us off, which ping-pong cannot see.
  b.add(exchange_at(HostTime{} + seconds(1), offset, microseconds(600), Duration{0}));
  b.add(exchange_at(HostTime{} + seconds(2), offset, microseconds(900), microseconds(900)));
  // An estimate that believes the biased sample: its bound still holds the truth.
  const SyncEstimate believed = exact(offset + microseconds(300));
  const auto at = HostTime{} + seconds(2);
  REQUIRE(b.at(believed, at));
  CHECK(to_microseconds(*b.at(believed, at)) == Approx(300).margin(1));
  // An estimate of the truth itself: the fast exchange gives 300 + |300 - 0|, the slow one 900 + 0.
  CHECK(to_microseconds(*b.at(exact(offset), at)) == Approx(600).margin(1));
}

TEST_CASE("the error bound grows with the time since its exchange, by the rate's uncertainty") {
  SyncErrorBound b({.horizon = seconds(64), .rate_sigmas = 5, .resolution = Duration{0}});
  b.add(exchange_at(HostTime{} + seconds(1), Duration{0}, microseconds(100), microseconds(100)));
  const SyncEstimate e = exact(Duration{0}, 1e-6);  // 1 ppm one sigma
  const auto mid = HostTime{} + seconds(1) + microseconds(100);
  CHECK(to_microseconds(*b.at(e, mid)) == Approx(100).margin(1));
  CHECK(to_microseconds(*b.at(e, mid + seconds(10))) == Approx(100 + 5 * 10).margin(1));
}

TEST_CASE("the error bound holds in every second of an asymmetric link, where the one sigma cannot") {
  TraceParams p;
  p.clock = {.offset_s = 50, .drift_ppm = 30, .random_walk_ppm = 0.003};
  p.link.latency = microseconds(400);
  p.link.jitter = microseconds(150);
  p.link.asymmetry = microseconds(300);
  p.link.spike_prob = 0.03;
  p.rate_hz = 4;
  p.burst = 4;
  p.length = seconds(300);
  const ExchangeTrace trace(p);
  RobustEstimator est;
  SyncErrorBound bound;
  std::size_t checked = 0;
  std::size_t outside_3_sigma = 0;
  for (const TracePoint& tp : trace.points()) {
    est.add(tp.exchange);
    bound.add(tp.exchange);
    const SyncEstimate e = est.estimate(tp.exchange.t4);
    if (!e.converged) {
      continue;
    }
    const double error = static_cast<double>(e.model.offset_at(tp.exchange.t4).count()) - tp.truth_t4_ns;
    const auto b = bound.at(e, tp.exchange.t4);
    REQUIRE(b);
    CHECK(std::abs(error) <= static_cast<double>(b->count()));
    ++checked;
    outside_3_sigma += std::abs(error) > 3 * static_cast<double>(e.uncertainty.count()) ? 1 : 0;
  }
  CHECK(checked > 1000);
  // The 150 us of offset error the asymmetry causes is far outside the one sigma.
  CHECK(outside_3_sigma > checked / 2);
}
