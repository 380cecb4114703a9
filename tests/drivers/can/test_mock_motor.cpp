#include <catch2/catch.hpp>

#include <cmath>

#include "core/config/airframe.hpp"
#include "core/sim/wiring.hpp"
#include "drivers/can/dronecan/esc_link.hpp"
#include "drivers/can/mock/mock_esc.hpp"
#include "drivers/can/mock/motor_model.hpp"
#include "drivers/edges/mock/sim_edge_source.hpp"
#include "procedures/commission/rpm_series.hpp"

using namespace timerig;
using namespace timerig::can;

namespace {
config::Airframe one_motor(const std::string& mock) {
  return config::Airframe::parse(config::ConfigNode::from_string(
      "airframe: t\nmotors:\n  - {position: a, esc_node_id: 5, serial: S1, mock: " + mock + "}\n", "test.yaml"));
}
}  // namespace

TEST_CASE("motor model: exact first-order response with separate up and down constants") {
  mock::MotorModel m({.tau_up = milliseconds(20), .tau_down = milliseconds(50), .rpm_max = 10000});
  m.set_target(SimTime{}, 6000);
  CHECK(m.rpm_at(SimTime::from_ns(20'000'000)) == Approx(6000 * (1 - std::exp(-1.0))));
  m.set_target(SimTime::from_ns(1'000'000'000), 1000);  // settled at 6000 by then
  CHECK(m.rpm_at(SimTime::from_ns(1'050'000'000)) == Approx(1000 + 5000 * std::exp(-1.0)).epsilon(1e-6));
  m.set_target(SimTime::from_ns(2'000'000'000), 50000);  // saturates
  CHECK(m.rpm_at(SimTime::from_ns(4'000'000'000)) == Approx(10000).epsilon(1e-6));
  // The angle is the integral of the speed, and time_of_revolutions inverts it.
  const double r = m.revolutions_at(SimTime::from_ns(2'100'000'000));
  const auto t = m.time_of_revolutions(r);
  REQUIRE(t);
  CHECK(std::abs(t->ns() - 2'100'000'000) < 100);
}

TEST_CASE("mock ESC: follows RawCommand after its dead time, tachometer edges give the revolution speed") {
  const auto af = one_motor(
      "{tau_up_ms: 30, tau_down_ms: 60, dead_time_ms: 8, rpm_max: 20000, telemetry_hz: 100, telemetry_hold: 2, "
      "telemetry_delay_ms: 3, noise_rpm: 0}");
  sim::SimWorld world(3);
  MockCanBus bus(world);
  mock::MockEsc esc(world, bus, af.motors()[0], mock::parse_mock_motor(*af.motors()[0].mock),
                    {.blades = 2, .tacho_line = sim::rig_input_line(4)});
  drivers::SimEdgeSource edges(world, sim::rig_input_line(4), "tacho", drivers::sim_capture_stamping());
  dronecan::EscLink link(bus, 100);
  std::vector<commission::RpmPoint> telemetry;
  std::vector<HostTime> all_edges;
  auto run = [&](double throttle, Duration d) {
    const SimTime end = world.now() + d;
    while (world.now() < end) {
      link.command({throttle});
      world.scheduler().run_for(milliseconds(10));
      link.poll([&](const dronecan::EscTelemetry& t) { telemetry.push_back({t.received, t.rpm}); });
      for (const auto& e : edges.take_edges()) {
        all_edges.push_back(e.canonical);
      }
    }
  };
  run(0.3, seconds(1));
  const SimTime step = world.now();
  run(0.5, seconds(1));
  // Dead time: the target changes 8 ms after the command frame was on the wire.
  CHECK(esc.model().target() == Approx(10000).epsilon(1e-3));
  CHECK(esc.throttle() == Approx(0.5).epsilon(1e-3));
  const auto revs = commission::revolutions_from_edges(all_edges, 2, milliseconds(100));
  REQUIRE(revs.size() > 100);
  // Each revolution's mean speed matches the ground truth's over the same interval (to the edge
  // stamps' microsecond).
  double worst = 0;
  for (const auto& iv : revs) {
    const double truth =
        60.0 * (esc.model().revolutions_at(sim::to_sim(iv.b)) - esc.model().revolutions_at(sim::to_sim(iv.a))) /
        to_seconds(iv.b - iv.a);
    // The model keeps only its current segment: compare after the last target change (step + 8 ms).
    if (iv.a > sim::to_host(step) + milliseconds(20)) {
      worst = std::max(worst, std::abs(iv.rpm - truth));
    }
  }
  // 1 µs capture quantization and ~2 µs photodiode jitter on a 6 ms revolution: well under 0.2 %.
  CHECK(worst < 20.0);
  // Telemetry: held pairs, noise-free, rounded to whole rpm.
  const auto held = commission::first_of_each_hold(telemetry);
  CHECK(held.size() < telemetry.size());
  CHECK(telemetry.back().rpm == Approx(10000).margin(1));
}
