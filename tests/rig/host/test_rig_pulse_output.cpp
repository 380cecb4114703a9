// RigPulseOutput through the rig factory on a simulated bench: a pulse requested in canonical time
// lands on the world's wire at that time (to within the sync uncertainty), and its fired report
// comes back in canonical time with an honest uncertainty. Also the factory's errors.

#include <catch2/catch.hpp>
#include <cmath>

#include "core/config/config_error.hpp"
#include "core/runtime/runtime.hpp"
#include "core/sim/wiring.hpp"
#include "rig/sim/sim_rig.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sync/make_estimator.hpp"
#include "tests/rig/sim/sim_bench.hpp"

using namespace timerig;
using namespace timerig::rig;

namespace {
/// The configuration error of opening a rig section, or "" when it opens.
std::string open_rig_error(const std::string& rig_section, Runtime& runtime) {
  try {
    (void)host::open_rig(testing::sim_bench(rig_section), runtime, make_clock_sync_estimator("robust"));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("a rig pulse output fires at the requested canonical time and reports it") {
  sim::SimWorld world(11);
  SimRuntime runtime(world);
  const auto bench = testing::sim_bench(
      "  driver: sim\n  serial: SIM-PULSE\n  lead_time_ms: 80\n  mock:\n    offset_s: 3.25\n    drift_ppm: -41\n"
      "    link: {latency_us: 400, jitter_us: 100}\n");
  auto rig = host::open_rig(bench, runtime, make_clock_sync_estimator("robust"));
  REQUIRE(rig->client().identity().serial == "SIM-PULSE");
  REQUIRE(rig->mock_sim_rig() != nullptr);
  rig->sync().start(1.0);
  runtime.wait_for(seconds(60));
  REQUIRE(rig->sync().estimate(runtime.now()).converged);

  auto led = rig->pulse_output(0, "led");
  REQUIRE(led->name() == "led");
  REQUIRE(led->lead_time() == milliseconds(80));
  auto& line = world.line(sim::rig_output_line(0));
  std::vector<HostTime> requested;
  for (int i = 0; i < 5; ++i) {
    const HostTime at = runtime.now() + milliseconds(300) + microseconds(137 * i);
    led->schedule(at, microseconds(250));
    requested.push_back(at);
    runtime.wait_for(seconds(1));
  }
  const auto fired = led->take_fired();
  REQUIRE(fired.size() == 5);
  const auto edges = line.transitions(SimTime{}, world.now());
  REQUIRE(edges.size() == 10);
  for (std::size_t i = 0; i < fired.size(); ++i) {
    CAPTURE(i);
    const double truth_ns = static_cast<double>(edges[2 * i].first.ns());  // sim time == canonical time
    const double sigma_ns = static_cast<double>(fired[i].uncertainty.count());
    REQUIRE(sigma_ns > 0);
    // On the wire where it was asked for, and reported where it really was, both within 4 sigma + 1 tick.
    CHECK(std::abs(truth_ns - static_cast<double>(requested[i].ns())) < 4 * sigma_ns + 1000);
    CHECK(std::abs(static_cast<double>(fired[i].fired.ns()) - truth_ns) < 4 * sigma_ns + 1000);
    CHECK_FALSE(fired[i].late);
    CHECK(fired[i].width == microseconds(250));
    CHECK(to_microseconds(edges[2 * i + 1].first - edges[2 * i].first) == Approx(250 * (1 - 41e-6)).margin(1.0));
  }
  // A pulse on a channel the rig does not have is refused up front.
  REQUIRE_THROWS_AS(rig->pulse_output(9), BadInput);
}

TEST_CASE("a rig pulse output refuses to schedule before the clock is synchronised") {
  sim::SimWorld world(3);
  SimRuntime runtime(world);
  auto rig = host::open_rig(testing::sim_bench("  driver: sim\n"), runtime, make_clock_sync_estimator("robust"));
  auto trigger = rig->pulse_output(1);
  REQUIRE(trigger->name() == "rig.out1");
  REQUIRE_THROWS_AS(trigger->schedule(runtime.now() + seconds(1), microseconds(10)), DeviceError);
}

TEST_CASE("the rig factory names unknown drivers and bad keys with file, line and key") {
  sim::SimWorld world(3);
  SimRuntime runtime(world);
  REQUIRE_THAT(open_rig_error("  driver: carrier-pigeon\n", runtime),
               Catch::Contains("test-bench.yaml:3") && Catch::Contains("rig.driver") && Catch::Contains("sim") &&
                   Catch::Contains("hid") && Catch::Contains("usb"));
  REQUIRE_THAT(open_rig_error("  driver: sim\n  lead_time_ms: -4\n", runtime), Catch::Contains("rig.lead_time_ms"));
  RealRuntime real;
  REQUIRE_THAT(open_rig_error("  driver: sim\n", real), Catch::Contains("simulated bench"));
}

TEST_CASE("the rig section's converge_us says what converged means on a slow link") {
  // A UART-like link: a millisecond of queueing jitter. The robust estimator's default 30 us gate is
  // out of reach there (an honest sigma stays far above it); the bench can declare a wider one.
  const std::string rig = "  driver: sim\n  mock: {drift_ppm: 12, link: {latency_us: 2000, jitter_us: 1000}}\n";
  auto converged_after_60s = [&](const std::string& extra) {
    sim::SimWorld world(8);
    SimRuntime runtime(world);
    auto device = host::open_rig(testing::sim_bench(rig + extra), runtime, make_clock_sync_estimator("robust"));
    device->sync().start(4.0);
    runtime.wait_for(seconds(60));
    const auto est = device->sync().estimate(runtime.now());
    REQUIRE_FALSE(est.empty);
    return std::make_pair(est.converged, to_microseconds(est.uncertainty));
  };
  const auto [by_default, sigma_us] = converged_after_60s("");
  CHECK_FALSE(by_default);
  CHECK(sigma_us > 30.0);
  const auto [declared, declared_sigma_us] = converged_after_60s("  converge_us: 400\n");
  CHECK(declared);
  CHECK(declared_sigma_us <= 400.0);

  sim::SimWorld world(3);
  SimRuntime runtime(world);
  REQUIRE_THAT(open_rig_error("  driver: sim\n  converge_us: 0\n", runtime), Catch::Contains("rig.converge_us"));
}
