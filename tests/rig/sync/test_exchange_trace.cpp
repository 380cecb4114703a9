#include <catch2/catch.hpp>

#include <cmath>

#include "rig/sync/exchange_trace.hpp"
#include "rig/sync/offset_sample.hpp"
#include "spec_traces.hpp"

using namespace timerig;
using namespace timerig::rig;

TEST_CASE("a trace is reproducible under its seed and differs under another") {
  const ExchangeTrace a(testing::spec_trace(50, 7, seconds(120)));
  const ExchangeTrace b(testing::spec_trace(50, 7, seconds(120)));
  const ExchangeTrace c(testing::spec_trace(50, 8, seconds(120)));
  REQUIRE(a.points().size() == b.points().size());
  bool any_difference = false;
  for (std::size_t i = 0; i < a.points().size(); ++i) {
    CHECK(a.points()[i].exchange.t2 == b.points()[i].exchange.t2);
    CHECK(a.points()[i].exchange.t4 == b.points()[i].exchange.t4);
    any_difference = any_difference || a.points()[i].exchange.t4 != c.points()[i].exchange.t4;
  }
  CHECK(any_difference);
}

TEST_CASE("an exchange's offset sample is the truth plus half the path asymmetry it met") {
  TraceParams p = testing::spec_trace(-47, 3, seconds(200));
  p.link.asymmetry = microseconds(80);
  const ExchangeTrace trace(p);
  for (const TracePoint& tp : trace.points()) {
    const auto asymmetry = static_cast<double>((tp.up - tp.down).count());
    const double expected = tp.truth_mid_ns + 0.5 * asymmetry;
    // The sample really belongs (up - down) / 2 after the midpoint, which a drifting clock turns
    // into drift * asymmetry / 2 of error; plus rounding.
    const double tolerance = 3.0 + 47e-6 * std::abs(asymmetry) / 2;
    CHECK(std::abs(static_cast<double>(offset_sample_ns(tp.exchange)) - expected) <= tolerance);
    // The rig's turnaround is timed on its own drifting clock: 47 ppm of 40 us is 2 ns.
    CHECK(std::llabs((tp.exchange.rtt() - (tp.up + tp.down)).count()) <= 3);
  }
}

TEST_CASE("the truth follows offset and drift of the oscillator") {
  TraceParams p = testing::spec_trace(50, 1, seconds(100));
  p.link.jitter = Duration{0};
  p.link.spike_prob = 0;
  const ExchangeTrace trace(p);
  const HostTime t = HostTime{} + seconds(60);
  CHECK(trace.truth_ns(t) == Approx(1234.5e9 + 50e-6 * 60e9).margin(1));
  CHECK(trace.points().front().truth_rate == Approx(50e-6));
}

TEST_CASE("spikes, losses and bursts occur as configured") {
  TraceParams p = testing::spec_trace(20, 11, seconds(4000));
  p.rate_hz = 1;
  p.burst = 1;
  p.link.loss_prob = 0.05;
  p.bursts.push_back({.start = seconds(1000), .length = seconds(100), .factor = 10});
  const ExchangeTrace trace(p);
  const double n = static_cast<double>(trace.points().size());
  CHECK(n == Approx(4000 * 0.95).epsilon(0.03));
  int spiked = 0;
  int in_burst = 0;
  for (const TracePoint& tp : trace.points()) {
    const double t = tp.exchange.t1.seconds();
    const bool burst = t >= 1000 && t < 1100;
    spiked += !burst && tp.exchange.rtt() > milliseconds(20) ? 1 : 0;
    if (burst) {
      ++in_burst;
      CHECK(tp.exchange.rtt() >= milliseconds(10));  // 10 x the 1 ms base round trip
    }
  }
  CHECK(in_burst > 80);
  CHECK(static_cast<double>(spiked) / (n - in_burst) == Approx(0.03).epsilon(0.25));
}

TEST_CASE("a rig reset restarts the rig's counter at zero") {
  TraceParams p = testing::spec_trace(50, 2, seconds(120));
  p.resets.push_back(seconds(60));
  const ExchangeTrace trace(p);
  const double before = trace.truth_ns(HostTime{} + seconds(59));
  const double after = trace.truth_ns(HostTime{} + seconds(61));
  CHECK(before == Approx(1234.5e9 + 50e-6 * 59e9).margin(1));
  // One second after the reset the counter reads about one second.
  CHECK(61e9 + after == Approx(1e9 * (1 + 50e-6)).margin(1));
}
