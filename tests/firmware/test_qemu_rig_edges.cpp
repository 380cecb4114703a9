// The rig's captured edges on the real firmware: the QEMU image opened through the bench factory
// (`rig: {driver: qemu}`), its clock synced over the emulated serial link by RigSync, and edges
// injected on its PPS input through qtest at host times the test records. RigCapturedEdgeSource
// must hand back every one, numbered without gaps, with a canonical stamp that the host's own
// injection time bounds: the rig cannot see an edge before it was injected, and the link's round
// trip (plus the claimed uncertainty) bounds how late the conversion may place it.

#include <catch2/catch.hpp>

#include <cmath>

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
  REQUIRE(edges.size() == injected.size());
  CHECK(capture.lost_edges() == 0);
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
    // Injection happens at `injected[i]` on the host; QEMU's vCPU takes the interrupt a little
    // later. The conversion may err by the sync's uncertainty, and the sync itself by up to half a
    // round trip on a descheduled emulator: 50 ms bounds both on this machine.
    const double late_ms = to_milliseconds(e.canonical - injected[i]);
    const double sigma_ms = to_milliseconds(e.uncertainty);
    INFO("edge " << late_ms << " ms after its injection, sigma " << sigma_ms << " ms");
    CHECK(late_ms > -3.0 * sigma_ms - 1.0);
    CHECK(late_ms < 50.0);
  }
  rig->sync().stop();
}
