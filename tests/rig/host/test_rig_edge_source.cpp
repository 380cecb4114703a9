// RigCapturedEdgeSource on the sim rig: edges of a world wire come back stamped by the rig's timer
// (exact to a tick against the simulator's truth) and placed on the canonical clock within the
// sync estimate's claimed uncertainty; edge reports lost on the link leave gaps in the numbering
// and are counted; an edge stamped before a rig reset gets no canonical stamp.

#include <catch2/catch.hpp>
#include <cmath>

#include "core/runtime/runtime.hpp"
#include "core/sim/wiring.hpp"
#include "drivers/edges/canonical_edge_source.hpp"
#include "rig/sim/sim_rig.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/host/rig_edge_source.hpp"
#include "rig/sync/make_estimator.hpp"
#include "tests/rig/sim/sim_bench.hpp"

using namespace timerig;
using namespace timerig::rig;

namespace {

/// A 100 Hz square wave on rig input `channel` from `from` for `count` rising edges; returns the
/// rising edges' true (canonical) times.
std::vector<HostTime> square_wave(sim::SimWorld& world, int channel, HostTime from, int count) {
  auto& line = world.line(sim::rig_input_line(channel));
  std::vector<HostTime> rises;
  for (int i = 0; i < count; ++i) {
    const SimTime rise = sim::to_sim(from) + milliseconds(10) * i + nanoseconds(317 * i);
    world.scheduler().schedule_at(rise, [&line, rise] { line.set(rise, 1.0); });
    world.scheduler().schedule_at(rise + milliseconds(2), [&line, rise] { line.set(rise + milliseconds(2), 0.0); });
    rises.push_back(sim::to_host(rise));
  }
  return rises;
}

}  // namespace

TEST_CASE("rig edge source: rig stamps exact to a tick, canonical stamps within the claimed uncertainty") {
  sim::SimWorld world(21);
  SimRuntime runtime(world);
  const auto bench = testing::sim_bench(
      "  driver: sim\n  serial: SIM-EDGES\n  mock:\n    offset_s: 7.5\n    drift_ppm: 31\n"
      "    link: {latency_us: 400, jitter_us: 200, spike_prob: 0.03, spike_ms: [20, 50], loss_prob: 0.01}\n");
  auto rig = host::open_synced_rig(bench, runtime, make_clock_sync_estimator("robust"), "test");
  host::RigCapturedEdgeSource capture(*rig, 3);
  CHECK(capture.name() == "rig.in3");
  const auto truth = square_wave(world, 3, runtime.now() + milliseconds(100), 3000);
  std::vector<drivers::RigEdge> edges;
  for (int i = 0; i < 70; ++i) {
    runtime.wait_for(milliseconds(500));
    for (auto& e : capture.take_edges()) {
      edges.push_back(e);
    }
  }
  // Only rising edges were asked for; some reports were lost on the 1 %-loss link.
  REQUIRE(edges.size() < truth.size());
  REQUIRE(edges.size() > truth.size() * 95 / 100);
  CHECK(capture.lost_edges() == truth.size() - edges.size());
  // Numbering: each gap is exactly the edges lost there, so the first edge's number and the gaps
  // name every true edge.
  std::size_t within_sigma = 0;
  std::uint64_t gaps = 0;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const auto& e = edges[i];
    REQUIRE(e.polarity == drivers::Polarity::rising);
    if (i > 0) {
      REQUIRE(e.sequence > edges[i - 1].sequence);
      gaps += e.sequence - edges[i - 1].sequence - 1;
    }
    const auto k = static_cast<std::size_t>(e.sequence - edges.front().sequence);
    REQUIRE(k < truth.size());
    const HostTime t = truth[k];
    // The rig's stamp: the simulator's rig time of the true instant, truncated to the 1 µs tick.
    const double rig_truth = static_cast<double>(t.ns()) + rig->mock_sim_rig()->mock_truth_offset_ns(t);
    CHECK(std::abs(static_cast<double>(e.source.ns()) - rig_truth) <= 1000.0);
    REQUIRE(e.canonical_valid);
    const double err = std::abs(static_cast<double>((e.canonical - t).count()));
    CHECK(err < 150e3);  // never far off, even through RTT spikes
    within_sigma += err <= 3.0 * static_cast<double>(e.uncertainty.count()) ? 1 : 0;
  }
  CHECK(gaps == capture.lost_edges());
  // The claimed one-sigma is honest: 3 sigma covers nearly every edge.
  CHECK(within_sigma >= edges.size() * 97 / 100);
  CHECK(capture.unconverted_edges() == 0);

  // The canonical view hands out the same edges in host time.
  drivers::CanonicalEdgeSource<domain::Rig> canonical(std::make_unique<host::RigCapturedEdgeSource>(*rig, 2));
  square_wave(world, 2, runtime.now() + milliseconds(50), 10);
  runtime.wait_for(seconds(1));
  const auto host_edges = canonical.take_edges();
  CHECK(host_edges.size() + canonical.lost_edges() == 10);
  for (const auto& e : host_edges) {
    CHECK(e.source == e.canonical);
    CHECK(e.source_name == "rig.in2");
  }
}

TEST_CASE("rig edge source: an edge stamped before a reset keeps its rig stamp but no canonical one") {
  sim::SimWorld world(5);
  SimRuntime runtime(world);
  const auto bench = testing::sim_bench(
      "  driver: sim\n  serial: SIM-RESET\n  mock:\n    offset_s: 2\n    drift_ppm: 10\n    reset_at_s: [40]\n"
      "    link: {latency_us: 300, jitter_us: 50}\n");
  auto rig = host::open_synced_rig(bench, runtime, make_clock_sync_estimator("robust"), "test");
  REQUIRE(runtime.now() < HostTime::from_ns(seconds(35).count()));
  host::RigCapturedEdgeSource capture(*rig, 1);
  runtime.wait_until(HostTime::from_ns(seconds(39).count()));
  square_wave(world, 1, runtime.now() + milliseconds(10), 5);  // before the reset at 40 s
  runtime.wait_until(HostTime::from_ns(seconds(45).count()));  // not taken until after it
  const auto before = capture.take_edges();
  REQUIRE(before.size() == 5);
  for (const auto& e : before) {
    CHECK_FALSE(e.canonical_valid);
  }
  CHECK(capture.unconverted_edges() == 5);
  // After the reset the input is configured again and, once sync has re-converged, edges convert.
  runtime.wait_until(HostTime::from_ns(seconds(90).count()));
  REQUIRE(rig->sync().estimate(runtime.now()).converged);
  const auto truth = square_wave(world, 1, runtime.now() + milliseconds(10), 5);
  runtime.wait_for(seconds(1));
  const auto after = capture.take_edges();
  REQUIRE(after.size() == 5);
  for (std::size_t i = 0; i < after.size(); ++i) {
    REQUIRE(after[i].canonical_valid);
    CHECK(std::abs(static_cast<double>((after[i].canonical - truth[i]).count())) < 100e3);
  }
  // The new boot's edges do not continue the old numbering.
  CHECK(after.front().sequence > before.back().sequence + 1);
}
