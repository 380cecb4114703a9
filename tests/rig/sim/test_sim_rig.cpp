// The simulated rig behind the host driver: its YAML keys and errors, and the protocol client
// against it — identify, timesync stamps against the simulator's truth, pulses that drive the world's
// wires at the requested rig time, edges of the world's wires stamped in rig time, counter wraps,
// resets with reconnection, a lossy, corrupting link, and commands retried through lost frames and
// lost acknowledgements without running twice.

#include <catch2/catch.hpp>
#include <cmath>

#include "core/config/config_error.hpp"
#include "core/runtime/runtime.hpp"
#include "core/sim/wiring.hpp"
#include "rig/sim/sim_rig.hpp"
#include "rig/host/rig_client.hpp"
#include "tests/rig/sim/sim_bench.hpp"
#include "tests/support/faulty_link.hpp"

using namespace timerig;
using namespace timerig::rig;
using rig::sim_port::SimRig;
using rig::sim_port::SimRigParams;

namespace {

SimRigParams params_of(const std::string& yaml) {
  const auto bench = testing::sim_bench(yaml);
  return SimRigParams::parse(bench.device("rig").node);
}

std::string config_error(const std::string& yaml) {
  try {
    (void)params_of(yaml);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

/// Offset rig - host from one exchange (the four-timestamp formula), in ns.
double exchange_offset_ns(const SyncExchange& x) {
  const double half_rtt = static_cast<double>(x.rtt().count()) / 2.0;
  return static_cast<double>(x.t2.ns()) - (static_cast<double>(x.t1.ns()) + half_rtt);
}

struct Fixture {
  explicit Fixture(const std::string& yaml) : world(7), runtime(world), rig(world, params_of(yaml)) {
    link = rig.make_link();
    client = std::make_unique<host::RigClient>(*link, runtime);
  }
  sim::SimWorld world;
  SimRuntime runtime;
  SimRig rig;
  std::unique_ptr<host::Link> link;
  std::unique_ptr<host::RigClient> client;
};

const char* kQuiet =
    "  driver: sim\n  serial: SIM-T\n  mock:\n    offset_s: 12.5\n    drift_ppm: 40\n"
    "    link: {latency_us: 300, jitter_us: 0, asymmetry_us: 0}\n";

}  // namespace

TEST_CASE("sim rig YAML: every key is read, and mistakes name file, line and key") {
  const auto p = params_of(
      "  driver: sim\n  serial: SIM-9\n  mock:\n    offset_s: -3\n    drift_ppm: 50\n    random_walk_ppm: 0.01\n"
      "    boot_at_s: 2\n    reset_at_s: [10, 20]\n    unplug_at_s: 30\n"
      "    link: {latency_us: 100, jitter_us: 200, spike_prob: 0.03, spike_ms: [20, 50], asymmetry_us: 30,"
      " loss_prob: 0.01, corrupt_prob: 0.02}\n");
  REQUIRE(p.serial == "SIM-9");
  REQUIRE(p.oscillator.offset_s == -3);
  REQUIRE(p.oscillator.drift_ppm == 50);
  REQUIRE(p.oscillator.random_walk_ppm == 0.01);
  REQUIRE(p.boot_at_s == 2);
  REQUIRE(p.reset_at_s == std::vector<double>{10, 20});
  REQUIRE(p.unplug_at_s == 30);
  REQUIRE_FALSE(params_of("  driver: sim\n").unplug_at_s);
  REQUIRE(p.link.spike_max_ms == 50);
  REQUIRE(p.link.asymmetry_us == 30);
  REQUIRE(p.link.corrupt_prob == 0.02);

  auto err = config_error("  driver: sim\n  mock:\n    drift_pmm: 3\n");
  REQUIRE_THAT(err, Catch::Contains("test-bench.yaml:5") && Catch::Contains("rig.mock.drift_pmm"));
  err = config_error("  driver: sim\n  mock:\n    link: {spike_ms: [50, 20]}\n");
  REQUIRE_THAT(err, Catch::Contains("rig.mock.link.spike_ms") && Catch::Contains("min <= max"));
  err = config_error("  driver: sim\n  mock:\n    link:\n      loss_prob: 2\n");
  REQUIRE_THAT(err, Catch::Contains(":6:") && Catch::Contains("rig.mock.link.loss_prob") && Catch::Contains("2"));
  err = config_error("  driver: sim\n  mock:\n    boot_at_s: 5\n    reset_at_s: [3]\n");
  REQUIRE_THAT(err, Catch::Contains("rig.mock.reset_at_s[0]"));
  err = config_error("  driver: sim\n  mock:\n    link: {latency_us: 10, asymmetry_us: -20}\n");
  REQUIRE_THAT(err, Catch::Contains("rig.mock.link.asymmetry_us"));
  err = config_error("  driver: sim\n  mock:\n    unplug_at_s: -1\n");
  REQUIRE_THAT(err, Catch::Contains("rig.mock.unplug_at_s") && Catch::Contains("-1"));
  err = config_error("  driver: sim\n  mock:\n    drift_ppm: fast\n");
  REQUIRE_THAT(err, Catch::Contains("rig.mock.drift_ppm") && Catch::Contains("fast"));
}

TEST_CASE("hello identifies the sim rig; a timesync exchange recovers the true offset to a microsecond") {
  Fixture f(kQuiet);
  const auto& id = f.client->hello();
  REQUIRE(id.serial == "SIM-T");
  REQUIRE(id.timer_hz == 1000000);
  REQUIRE(id.counter_bits == 32);
  REQUIRE(id.boot_counter == 1);
  REQUIRE(id.output_channels == SimRig::kOutputs);
  f.runtime.wait_for(seconds(100));
  for (int i = 0; i < 5; ++i) {
    const auto x = f.client->timesync();
    REQUIRE(x.has_value());
    // 300 us each way, the rig's 30 us turnaround removed from the RTT.
    REQUIRE(std::abs(to_microseconds(x->rtt()) - 600.0) < 2.0);
    REQUIRE(to_microseconds(x->t3 - x->t2) == Approx(30.0).margin(1.0));
    const double truth = f.rig.mock_truth_offset_ns(x->midpoint());
    REQUIRE(std::abs(exchange_offset_ns(*x) - truth) < 1500.0);
    // The truth itself follows offset_s + drift: 12.5 s + 40 ppm of elapsed host time.
    REQUIRE(truth == Approx(12.5e9 + 40e-6 * static_cast<double>(x->midpoint().ns())).margin(50.0));
    f.runtime.wait_for(seconds(1));
  }
}

TEST_CASE("asymmetry biases the exchange offset by half of it: the one error ping-pong cannot see") {
  Fixture f("  driver: sim\n  mock:\n    link: {latency_us: 300, asymmetry_us: 100}\n");
  f.client->hello();
  const auto x = f.client->timesync();
  REQUIRE(x.has_value());
  const double error_us = (exchange_offset_ns(*x) - f.rig.mock_truth_offset_ns(x->midpoint())) / 1000.0;
  REQUIRE(error_us == Approx(50.0).margin(1.5));
}

TEST_CASE("a scheduled pulse drives the world's output wire at the requested rig time") {
  Fixture f(kQuiet);
  f.client->hello();
  auto& line = f.world.line(sim::rig_output_line(2));
  f.runtime.wait_for(seconds(3));
  const auto x = f.client->timesync();
  REQUIRE(x.has_value());
  const RigTime at = x->t3 + milliseconds(200);
  const auto id = f.client->schedule_pulse(2, at, microseconds(500));
  f.runtime.wait_for(milliseconds(400));
  const auto pulses = f.client->take_pulses();
  REQUIRE(pulses.size() == 1);
  REQUIRE(pulses[0].pulse_id == id);
  REQUIRE(pulses[0].channel == 2);
  REQUIRE_FALSE(pulses[0].late);
  REQUIRE(pulses[0].fired == at);
  REQUIRE(pulses[0].width == microseconds(500));
  // On the wire: the rising edge is where the rig's clock read `at`, per the simulator's truth.
  const auto edges = line.transitions(SimTime{}, f.world.now());
  REQUIRE(edges.size() == 2);
  const double rise_host_ns = static_cast<double>(edges[0].first.ns());
  const double truth = f.rig.mock_truth_offset_ns(HostTime::from_ns(edges[0].first.ns()));
  REQUIRE(std::abs(static_cast<double>(at.ns()) - (rise_host_ns + truth)) < 1000.0);
  REQUIRE(edges[0].second == 1.0);
  REQUIRE(to_microseconds(edges[1].first - edges[0].first) == Approx(500.0).margin(0.1));

  // A pulse requested for a time already past fires at once and says so.
  f.client->schedule_pulse(2, x->t3, microseconds(100));
  f.runtime.wait_for(milliseconds(50));
  const auto late = f.client->take_pulses();
  REQUIRE(late.size() == 1);
  REQUIRE(late[0].late);
}

TEST_CASE("edges on a world input wire come back stamped in rig time") {
  Fixture f(kQuiet);
  f.client->hello();
  f.client->configure_input(1, protocol::kEdgesBoth);
  auto& line = f.world.line(sim::rig_input_line(1));
  std::vector<SimTime> truth_times;
  for (int i = 0; i < 5; ++i) {
    const SimTime rise = SimTime::from_ns(seconds(2 + i).count() + 123456);
    f.world.scheduler().schedule_at(rise, [&line, rise] { line.set(rise, 1.0); });
    f.world.scheduler().schedule_at(rise + milliseconds(1), [&line, rise] { line.set(rise + milliseconds(1), 0.0); });
    truth_times.push_back(rise);
    truth_times.push_back(rise + milliseconds(1));
  }
  f.runtime.wait_for(seconds(8));
  const auto edges = f.client->take_edges();
  REQUIRE(edges.size() == 10);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    REQUIRE(edges[i].channel == 1);
    REQUIRE(edges[i].edge == (i % 2 == 0 ? protocol::Edge::rising : protocol::Edge::falling));
    const double expect =
        static_cast<double>(truth_times[i].ns()) + f.rig.mock_truth_offset_ns(HostTime::from_ns(truth_times[i].ns()));
    REQUIRE(std::abs(static_cast<double>(edges[i].stamp.ns()) - expect) < 1000.0);
    REQUIRE(edges[i].dropped == 0);
  }
}

TEST_CASE("timesync across the 32-bit counter wrap stays consistent with the truth") {
  Fixture f(kQuiet);
  f.client->hello();
  // The test hook starts the counter 2 s before its 3rd wrap.
  const std::uint64_t start = 3 * (1ULL << 32U) - 2000000;
  f.client->set_counter(start);
  for (int i = 0; i < 6; ++i) {
    const auto x = f.client->timesync();
    REQUIRE(x.has_value());
    const double truth = f.rig.mock_truth_offset_ns(x->midpoint());
    REQUIRE(std::abs(exchange_offset_ns(*x) - truth) < 1500.0);
    f.runtime.wait_for(seconds(1));
  }
  const auto status = f.client->status();
  REQUIRE(status.has_value());
  REQUIRE(+status->now_ticks > 3 * (1ULL << 32U));
}

TEST_CASE("a rig reset is detected by its boot counter; the client restores input configuration") {
  Fixture f("  driver: sim\n  mock:\n    offset_s: 5\n    reset_at_s: [10]\n    link: {latency_us: 300}\n");
  f.client->hello();
  f.client->configure_input(0, static_cast<std::uint8_t>(protocol::Edge::rising));
  int resets = 0;
  std::uint32_t boots_seen = 0;
  f.client->on_reset([&](const host::RigIdentity& id) {
    ++resets;
    boots_seen = id.boot_counter;
  });
  f.runtime.wait_for(seconds(9));
  const auto before = f.client->timesync();
  REQUIRE(before.has_value());
  f.runtime.wait_for(seconds(2));
  REQUIRE(resets == 1);
  REQUIRE(boots_seen == 2);
  REQUIRE(f.client->stats().resets_seen == 1);
  const auto after = f.client->timesync();
  REQUIRE(after.has_value());
  // The counter restarted from zero 50 ms after the reset: the offset dropped by the rig time
  // reached by then (5 s of offset + 10 s of running) and the downtime.
  const double jump_s = (exchange_offset_ns(*after) - exchange_offset_ns(*before)) * 1e-9;
  REQUIRE(jump_s == Approx(-(5.0 + 10.0 + 0.05)).margin(0.01));
  REQUIRE(std::abs(exchange_offset_ns(*after) - f.rig.mock_truth_offset_ns(after->midpoint())) < 1500.0);
  // Capture was re-enabled after the reset without the test asking again.
  auto& line = f.world.line(sim::rig_input_line(0));
  const SimTime rise = f.world.now() + milliseconds(100);
  f.world.scheduler().schedule_at(rise, [&line, rise] { line.set(rise, 1.0); });
  f.runtime.wait_for(milliseconds(200));
  REQUIRE(f.client->take_edges().size() == 1);
}

TEST_CASE("a lossy, corrupting link loses exchanges but never delivers a wrong one") {
  Fixture f(
      "  driver: sim\n  mock:\n    offset_s: 1\n    link: {latency_us: 300, loss_prob: 0.2, corrupt_prob: 0.3}\n");
  f.client->hello(milliseconds(100), 20);
  int answered = 0;
  for (int i = 0; i < 200; ++i) {
    const auto x = f.client->timesync(milliseconds(50));
    if (x) {
      ++answered;
      REQUIRE(std::abs(exchange_offset_ns(*x) - f.rig.mock_truth_offset_ns(x->midpoint())) < 1500.0);
    }
    f.runtime.wait_for(milliseconds(100));
  }
  // Lost or corrupted in either direction: roughly (0.8 * 0.7)^2 of exchanges survive.
  REQUIRE(answered > 40);
  REQUIRE(answered < 120);
  REQUIRE(f.client->stats().frames_rejected > 0);
  REQUIRE(f.client->take_errors().size() > 0);  // the rig complained about frames corrupted on the way in
}

namespace {

/// Rising edges the world's output wire `channel` made so far.
int pulses_on_wire(sim::SimWorld& world, std::uint8_t channel) {
  int n = 0;
  for (const auto& [when, level] : world.line(sim::rig_output_line(channel)).transitions(SimTime{}, world.now())) {
    n += level == 1.0 ? 1 : 0;
  }
  return n;
}

/// The rig time `ahead` from now, from one exchange (good to the link's latency).
RigTime rig_time_ahead(Runtime& runtime, const SyncExchange& x, Duration ahead) {
  return x.t3 + (runtime.now() - x.t4) + ahead;
}

}  // namespace

TEST_CASE("commands on a link losing 5 % of frames each way are retried until answered: every pulse fires once") {
  Fixture f("  driver: sim\n  mock:\n    offset_s: 1\n    link: {latency_us: 300, jitter_us: 50, loss_prob: 0.05}\n");
  f.client->hello(milliseconds(100), 20);
  for (std::uint8_t ch = 0; ch < 8; ++ch) {
    f.client->configure_input(ch, static_cast<std::uint8_t>(protocol::Edge::rising));  // each one answered
  }
  std::optional<SyncExchange> x;
  while (!x) x = f.client->timesync();
  constexpr int kPulses = 120;
  for (int i = 0; i < kPulses; ++i) {
    const auto ch = static_cast<std::uint8_t>(i % 4);
    f.client->schedule_pulse(ch, rig_time_ahead(f.runtime, *x, milliseconds(100)), microseconds(200));
    f.runtime.wait_for(milliseconds(5));
  }
  f.runtime.wait_for(seconds(1));
  int on_wires = 0;
  for (std::uint8_t ch = 0; ch < 4; ++ch) on_wires += pulses_on_wire(f.world, ch);
  CHECK(on_wires == kPulses);  // none lost with its command, none doubled by a retry
  const auto& stats = f.client->stats();
  INFO(stats.commands_resent << " commands sent again");
  CHECK(stats.commands_resent > 0);
  CHECK(stats.commands_expired == 0);
  CHECK(f.client->commands_pending() == 0);
  CHECK(f.client->take_errors().empty());
  const auto status = f.client->status(seconds(1));
  REQUIRE(status.has_value());
  CHECK(+status->commands_repeated > 0);  // some answers were lost, not the commands
}

TEST_CASE("an acknowledgement lost rather than its command: the retry gets the answer, nothing runs twice") {
  sim::SimWorld world(7);
  SimRuntime runtime(world);
  SimRig rig(world, params_of(kQuiet));
  auto sim_link = rig.make_link();
  test::FaultyLink link(*sim_link, 3);
  host::RigClient client(link, runtime);
  client.hello();
  link.drop_from_rig = test::drop_first_ack_of_each_command();
  client.configure_input(0, static_cast<std::uint8_t>(protocol::Edge::rising));
  const std::uint64_t loaded = 5'000'000'000ULL;
  const HostTime load_sent = runtime.now();
  client.set_counter(loaded);
  std::optional<SyncExchange> x;
  while (!x) x = client.timesync();
  // Run once: the counter counts from the first arrival of the load, not from a retry's.
  const double ran_for_us = to_microseconds(x->t1 - load_sent);
  CHECK(static_cast<double>(client.rig_to_ticks(x->t2)) - static_cast<double>(loaded) ==
        Approx(ran_for_us).margin(1000.0));
  constexpr int kPulses = 10;
  for (int i = 0; i < kPulses; ++i) {
    client.schedule_pulse(1, rig_time_ahead(runtime, *x, milliseconds(100 + 20 * i)), microseconds(100));
  }
  runtime.wait_for(seconds(1));
  CHECK(pulses_on_wire(world, 1) == kPulses);
  CHECK(link.frames_dropped() == 2 + kPulses);  // every command's first answer
  CHECK(client.stats().commands_resent >= 2 + kPulses);
  CHECK(client.stats().commands_expired == 0);
  const auto pulses = client.take_pulses();
  CHECK(pulses.size() == static_cast<std::size_t>(kPulses));  // one report each
  link.drop_from_rig = nullptr;
  const auto status = client.status();
  REQUIRE(status.has_value());
  CHECK(+status->commands_repeated == 2 + kPulses);
}
