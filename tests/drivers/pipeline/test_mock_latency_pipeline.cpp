// The simulated message pipeline against what it was told: exact latencies through fixed stages,
// leaks that grow with simulated minutes, drops at their probability, queueing behind competing
// traffic, and nothing published after stop().
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/sim/sim_world.hpp"
#include "drivers/pipeline/mock/mock_latency_pipeline.hpp"

using namespace timerig;
using namespace timerig::drivers::pipeline;

namespace {
PipelineConfig fixed_pipeline(double rate_hz) {
  PipelineConfig c;
  c.rate_hz = rate_hz;
  c.stages.push_back({"readout", stats::make_fixed(milliseconds(1)), 0});
  c.stages.push_back({"queue", stats::make_fixed(milliseconds(2)), 0});
  c.link_service = stats::make_fixed(microseconds(100));
  return c;
}

struct Run {
  std::vector<Delivery> deliveries;
  PipelineCounters counters;
  std::uint64_t measured = 0;
};

Run run_for(PipelineConfig config, Duration length, const std::optional<LinkTraffic>& traffic = std::nullopt,
            std::uint64_t seed = 7) {
  sim::SimWorld world(seed);
  MockLatencyPipeline p(world, std::move(config));
  Run r;
  p.start(
      sim::to_host(world.now() + length), [&](const Delivery& d) { r.deliveries.push_back(d); }, traffic);
  world.scheduler().run_until(world.now() + length + p.in_flight_grace());
  r.counters = p.counters();
  r.measured = p.messages();
  return r;
}
}  // namespace

TEST_CASE("a pipeline of fixed stages publishes every message exactly their sum (and the link) late") {
  const auto r = run_for(fixed_pipeline(50), seconds(10));
  REQUIRE(r.deliveries.size() == 500);
  CHECK(r.counters.published == 500);
  CHECK(r.counters.lost == 0);
  CHECK(r.counters.traffic == 0);
  for (const auto& d : r.deliveries) {
    CHECK(d.published - d.measured == microseconds(3100));
  }
  // Measured at the configured rate, from the start.
  CHECK(r.deliveries[1].measured - r.deliveries[0].measured == milliseconds(20));
}

TEST_CASE("a leaking stage grows by its rate per simulated minute") {
  auto c = fixed_pipeline(10);
  c.stages[1].leak_us_per_min = 60;
  const auto r = run_for(c, seconds(600));
  REQUIRE(r.deliveries.size() == 6000);
  const Duration first = r.deliveries.front().published - r.deliveries.front().measured;
  const Duration last = r.deliveries.back().published - r.deliveries.back().measured;
  CHECK(first == microseconds(3100));
  // The last message is measured 599.9 s in: 599.9 us of leak.
  CHECK(to_microseconds(last - first) == Approx(599.9).margin(0.01));
}

TEST_CASE("dropped messages are counted as lost at their probability and leave the rest as they were") {
  auto c = fixed_pipeline(100);
  c.drop_prob = 0.2;
  const auto r = run_for(c, seconds(100));
  REQUIRE(r.measured == 10000);
  CHECK(r.counters.published + r.counters.lost == r.measured);
  CHECK(r.deliveries.size() == r.counters.published);
  // Binomial(10000, 0.2): sigma 40.
  CHECK(std::abs(static_cast<double>(r.counters.lost) - 2000.0) < 4 * 40.0);
  for (const auto& d : r.deliveries) {
    CHECK(d.published - d.measured == microseconds(3100));
  }
}

TEST_CASE("competing traffic on the shared link makes messages queue") {
  const LinkTraffic traffic{2000, stats::make_fixed(microseconds(300))};  // 60 % of the link busy
  const auto quiet = run_for(fixed_pipeline(100), seconds(20));
  const auto loaded = run_for(fixed_pipeline(100), seconds(20), traffic);
  REQUIRE(quiet.deliveries.size() == loaded.deliveries.size());
  CHECK(loaded.counters.traffic > 35000);
  CHECK(loaded.counters.traffic < 45000);
  double quiet_sum = 0;
  double loaded_sum = 0;
  for (std::size_t i = 0; i < quiet.deliveries.size(); ++i) {
    quiet_sum += to_microseconds(quiet.deliveries[i].published - quiet.deliveries[i].measured);
    loaded_sum += to_microseconds(loaded.deliveries[i].published - loaded.deliveries[i].measured);
    CHECK(!(loaded.deliveries[i].published - loaded.deliveries[i].measured < microseconds(3100)));
  }
  const auto n = static_cast<double>(quiet.deliveries.size());
  // M/D/1-like waiting behind 300 us jobs at 60 % load is a few hundred microseconds on average.
  CHECK(loaded_sum / n - quiet_sum / n > 100.0);
}

TEST_CASE("stalls publish nothing, stop() ends publishing, and a pipeline runs once") {
  sim::SimWorld world(1);
  auto c = fixed_pipeline(10);
  c.stalls.push_back({seconds(2), seconds(3)});
  MockLatencyPipeline p(world, c);
  std::vector<Delivery> got;
  const SimTime t0 = world.now();
  p.start(
      sim::to_host(t0 + seconds(100)), [&](const Delivery& d) { got.push_back(d); }, std::nullopt);
  world.scheduler().run_until(t0 + seconds(8));
  for (const auto& d : got) {
    const double at = to_seconds(sim::to_sim(d.measured) - t0);
    CHECK((at < 2.0 || at >= 5.0));
  }
  // 0..2 s and 5..8 s at 10 Hz (the message measured at 8 s is still in flight).
  CHECK(got.size() == 50);
  p.stop();
  const auto before = got.size();
  world.scheduler().run_until(t0 + seconds(20));
  CHECK(got.size() == before);
  CHECK_THROWS_AS(p.start(
                      sim::to_host(world.now() + seconds(1)), [](const Delivery&) {}, std::nullopt),
                  std::logic_error);
}
