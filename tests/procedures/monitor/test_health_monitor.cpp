#include <catch2/catch.hpp>

#include "core/sim/sim_world.hpp"
#include "drivers/pipeline/mock/mock_latency_pipeline.hpp"
#include "procedures/monitor/health_monitor.hpp"

using namespace timerig;
using namespace timerig::procedures::monitor;

namespace {
HostTime at_s(double s) { return HostTime::from_ns(0) + from_seconds(s); }
bool has_alarm(const AdapterHealth& h, const std::string& word) {
  for (const auto& a : h.alarms) {
    if (a.find(word) != std::string::npos) {
      return true;
    }
  }
  return false;
}
}  // namespace

TEST_CASE("the sliding window forgets old latencies and the watchdog sees the p99 approach the budget") {
  MonitorConfig c;
  c.window = seconds(5);
  c.budget_p99_ms = 10.0;
  HealthMonitor m(c, at_s(0));
  const auto a = m.add_adapter("cam");
  std::vector<AdapterHealth> h;
  for (int s = 0; s < 20; ++s) {
    // 8 ms for ten seconds, then 9.5 ms: within 90 % of the budget.
    const Duration latency = s < 10 ? milliseconds(8) : microseconds(9500);
    for (int k = 0; k < 10; ++k) {
      m.observe(a, at_s(s + k * 0.1), latency);
    }
    h.push_back(m.tick(at_s(s + 1)).at(0));
  }
  CHECK(h[4].n == 50);
  CHECK(h[9].n == 50);  // bounded: five seconds of messages, not ten
  CHECK(*h[9].p99_ms == Approx(8.0).epsilon(0.003));
  CHECK(h[9].alarms.empty());
  CHECK(has_alarm(h[10], "approaches"));
  CHECK(*h[19].p99_ms == Approx(9.5).epsilon(0.003));
  CHECK(*h[19].p50_ms == Approx(9.5).epsilon(0.003));
}

TEST_CASE("a stalled publisher raises a staleness alarm that clears when it resumes") {
  sim::SimWorld world(3);
  drivers::pipeline::PipelineConfig pc;
  pc.rate_hz = 20;
  pc.stages.push_back({"stage", stats::make_uniform(milliseconds(2), milliseconds(4)), 0});
  pc.stalls.push_back({seconds(10), seconds(3)});
  MonitorConfig c;
  c.stale_after = milliseconds(500);
  HealthMonitor m(c, sim::to_host(world.now()));
  const auto a = m.add_adapter("pipeline");
  drivers::pipeline::MockLatencyPipeline p(world, pc);
  p.start(
      at_s(20), [&](const drivers::pipeline::Delivery& d) { m.observe(a, d.published, d.published - d.measured); },
      std::nullopt);
  std::vector<bool> stale;
  for (int s = 1; s <= 20; ++s) {
    world.scheduler().run_until(SimTime::from_ns(0) + seconds(s));
    stale.push_back(has_alarm(m.tick(at_s(s)).at(0), "stale"));
  }
  // The stall covers [10 s, 13 s): ticks at 11, 12 and 13 s find the last publish over 0.5 s old.
  for (int s = 1; s <= 20; ++s) {
    INFO("t = " << s);
    CHECK(stale[s - 1] == (s >= 11 && s <= 13));
  }
}

TEST_CASE("growing sync residuals and residuals beyond their uncertainty raise alarms") {
  MonitorConfig c;
  HealthMonitor m(c, at_s(0));
  double residual = 1.0;
  double sigma = 5.0;
  m.add_adapter("rig", [&] { return std::optional<SyncReading>({residual, sigma, true}); });
  std::vector<AdapterHealth> h;
  for (int s = 1; s <= 60; ++s) {
    // Steady noise for 20 s, then a residual that grows by 0.2 us per second (a drifting model).
    residual = s <= 20 ? 1.0 + 0.3 * ((s * 7) % 5 - 2) : 1.0 + 0.2 * (s - 20);
    sigma = s <= 50 ? 5.0 : 2.0;  // then the estimator claims more confidence than it has
    h.push_back(m.tick(at_s(s)).at(0));
  }
  for (int s = 1; s <= 20; ++s) {
    CHECK_FALSE(has_alarm(h[s - 1], "sync"));
  }
  CHECK(has_alarm(h[44], "growing"));       // 25 s into the growth, the window holds only growth
  CHECK_FALSE(has_alarm(h[44], "beyond"));  // 6 us is within 3 sigma of 5 us
  CHECK(has_alarm(h[59], "beyond"));        // 9 us is not within 3 sigma of 2 us
}

TEST_CASE("a sync residual within its path allowance is no alarm, beyond it is one") {
  MonitorConfig c;
  HealthMonitor m(c, at_s(0));
  SyncReading next{.residual_us = 400, .uncertainty_us = 10, .converged = true, .allowance_us = 380};
  const auto a = m.add_adapter("rig-sync", [&] { return std::optional<SyncReading>(next); });
  m.observe(a, at_s(0.5), milliseconds(1));
  // 400 us off, but the exchange's own round trip could hide 380 us of it: 3 sigma + 380 = 410.
  auto h = m.tick(at_s(1)).at(0);
  CHECK_FALSE(has_alarm(h, "sync"));
  REQUIRE(h.to_json()["sync"].contains("allowance_us"));
  next.allowance_us = 300;  // 3 sigma + 300 = 330 < 400
  m.observe(a, at_s(1.5), milliseconds(1));
  h = m.tick(at_s(2)).at(0);
  CHECK(has_alarm(h, "sync residual"));
  CHECK(m.alarms_raised() == 1);
}

TEST_CASE("adapter options: no budget check and a longer staleness limit for a slow publisher") {
  MonitorConfig c;
  c.budget_p99_ms = 5.0;
  c.stale_after = milliseconds(500);
  HealthMonitor m(c, at_s(0));
  const auto fast = m.add_adapter("camera");
  const auto slow =
      m.add_adapter("rig-sync", nullptr, AdapterOptions{.checks_budget = false, .stale_after = seconds(3)});
  for (int s = 0; s < 6; ++s) {
    m.observe(fast, at_s(s + 0.9), milliseconds(20));  // over budget
    if (s % 2 == 0) {
      m.observe(slow, at_s(s + 0.1), milliseconds(20));  // over budget too, every 2 s
    }
    const auto h = m.tick(at_s(s + 1));
    CHECK(has_alarm(h[0], "budget"));
    CHECK_FALSE(has_alarm(h[1], "budget"));
    CHECK_FALSE(has_alarm(h[1], "stale"));  // 1.9 s at most since its last publish
  }
  // Three and a half seconds of silence pass the slow adapter's own limit.
  const auto h = m.tick(at_s(9.7));
  CHECK(has_alarm(h[1], "stale"));
}
