// The rig's captured edges on the real firmware: the QEMU image opened through the bench factory
// (`rig: {driver: qemu}`), its clock synced over the emulated serial link by RigSync, and edges
// injected on its PPS input through qtest at host times the test records. RigCapturedEdgeSource
// must hand back every one, numbered without gaps, with a canonical stamp that the host's own
// injection time bounds: the rig cannot see an edge before it was injected, and the link's round
// trip (plus the claimed uncertainty) bounds how late the conversion may place it.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/host/rig_edge_source.hpp"
#include "rig/qemu/qemu_link.hpp"
#include "rig/sync/robust_estimator.hpp"

using namespace timerig;

TEST_CASE("qemu rig: injected PPS edges come back through RigCapturedEdgeSource on the canonical clock") {
  const auto bench = config::Bench::parse(config::ConfigNode::from_string(
      std::string("bench: qemu-edges\nrig:\n  driver: qemu\n  firmware: ") + TIMERIG_QEMU_FIRMWARE + "\n",
      "qemu-edges.yaml"));
  RealRuntime runtime;
  rig::RobustConfig config;
  config.converge_sigma = milliseconds(1);  // QEMU's link: round trips of milliseconds, not microseconds
  auto rig = rig::host::open_rig(bench, runtime, std::make_unique<rig::RobustEstimator>(config));
  auto* injector = dynamic_cast<rig::host::EdgeInjector*>(&rig->link());
  REQUIRE(injector != nullptr);
  rig->sync().set_acquisition_rate(10.0);
  rig->sync().start(4.0);
  runtime.wait_for(seconds(4));
  REQUIRE_FALSE(rig->sync().estimate(runtime.now()).empty);

  rig::host::RigCapturedEdgeSource capture(*rig, 0);
  std::vector<HostTime> injected;
  for (int i = 0; i < 20; ++i) {
    injected.push_back(runtime.now());
    injector->set_input(0, true);
    runtime.wait_for(milliseconds(20));
    injector->set_input(0, false);
    runtime.wait_for(milliseconds(30));
  }
  runtime.wait_for(milliseconds(300));
  const auto edges = capture.take_edges();
  // A host that stalls QEMU across two injections can merge them into one interrupt (the EXTI
  // pending bit latches once); the rig logs, and numbers, what it saw.
  REQUIRE(edges.size() <= injected.size());
  REQUIRE(edges.size() + 2 >= injected.size());
  CHECK(capture.lost_edges() == 0);
  std::vector<double> late_ms;
  std::size_t previous_index = 0;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    CAPTURE(i);
    const auto& e = edges[i];
    CHECK(e.polarity == drivers::Polarity::rising);
    CHECK(e.source_name == "rig.in0");
    if (i > 0) {
      CHECK(e.sequence == edges[i - 1].sequence + 1);
      CHECK(e.source > edges[i - 1].source);
    }
    REQUIRE(e.canonical_valid);
    // Injection happens at `injected[k]` on the host; QEMU's vCPU takes the interrupt later, by
    // a millisecond or two, or by tens when the host deschedules the emulator. What the conversion
    // must never do is place an edge before its injection (beyond its claimed uncertainty).
    const double sigma_ms = to_milliseconds(e.uncertainty);
    // The injection this edge is: the last one the conversion does not place it before.
    const HostTime latest_possible = e.canonical + from_milliseconds(3.0 * sigma_ms + 1.0);
    const auto after = std::upper_bound(injected.begin(), injected.end(), latest_possible);
    REQUIRE(after != injected.begin());  // placed before every injection: the conversion is wrong
    const auto index = static_cast<std::size_t>(std::prev(after) - injected.begin());
    const double late = to_milliseconds(e.canonical - injected[index]);
    INFO("edge " << late << " ms after injection " << index << ", sigma " << sigma_ms << " ms");
    // Edge i is injection i, or a later one when earlier ones merged: never an earlier one, never
    // one it shares with the previous edge (which a conversion placing edges too early would do).
    CHECK(index >= i);
    CHECK(index <= i + 2);
    if (i > 0) {
      CHECK(index > previous_index);
    }
    previous_index = index;
    CHECK(late < 1000.0);
    late_ms.push_back(late);
  }
  // Typically the edge lands within milliseconds: a conversion off by more shows in the median.
  std::sort(late_ms.begin(), late_ms.end());
  INFO("median lateness " << late_ms[late_ms.size() / 2] << " ms");
  CHECK(late_ms[late_ms.size() / 2] < 20.0);
  rig->sync().stop();
}
