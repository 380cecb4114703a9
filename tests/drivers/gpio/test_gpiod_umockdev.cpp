// libgpiod v1 backends against a GPIO chip emulated by umockdev. Runs under umockdev-wrapper; run
// directly it exits 77 (skipped) with the reason.

#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/errors.hpp"
#include "drivers/gpio/gpiod_edge_source.hpp"
#include "drivers/gpio/gpiod_line_output.hpp"
#include "drivers/output/pulse_output_registry.hpp"
#include "procedures/trigger_sync/trigger_line.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "tests/drivers/gpio/gpio_chip_emulation.hpp"
#include "tests/support/device_context.hpp"

using namespace timerig;
using namespace timerig::drivers;

namespace {
class ManualClock final : public HostClock {
 public:
  [[nodiscard]] HostTime now() const override { return t; }
  HostTime t{};
};
constexpr std::uint64_t kS = 1000000000ULL;
}  // namespace

TEST_CASE("gpiod edges: kernel stamps, both polarities, debounce lockout") {
  test::GpioChipEmulation chip;
  GpiodEdgeOptions o;
  o.chip = "/dev/gpiochip0";
  o.offset = 3;
  o.debounce = milliseconds(1);
  o.consumer = "timerig-pps";
  GpiodEdgeSource src(o);
  CHECK(chip.event_offset == 3);
  CHECK(chip.event_flags == (GPIOEVENT_REQUEST_RISING_EDGE | GPIOEVENT_REQUEST_FALLING_EDGE));
  CHECK(chip.consumer() == "timerig-pps");

  chip.push_event(100 * kS, true);
  chip.push_event(100 * kS + 20000, false);  // contact bounce: 20 µs and 40 µs after the edge
  chip.push_event(100 * kS + 40000, true);
  chip.push_event(100 * kS + 500000000, false);
  chip.push_event(101 * kS + 7, true);
  src.poll(milliseconds(100));
  const auto edges = src.take_edges();
  REQUIRE(edges.size() == 3);
  CHECK(edges[0].canonical.ns() == static_cast<std::int64_t>(100 * kS));
  CHECK(edges[0].polarity == Polarity::rising);
  CHECK(edges[1].canonical.ns() == static_cast<std::int64_t>(100 * kS + 500000000));
  CHECK(edges[1].polarity == Polarity::falling);
  CHECK(edges[2].canonical.ns() == static_cast<std::int64_t>(101 * kS + 7));
  CHECK(edges[2].sequence == 3);
  CHECK(src.bounces() == 2);
  src.poll(milliseconds(10));  // nothing pending: times out without edges
  CHECK(src.take_edges().empty());
}

TEST_CASE("gpiod edges: stamps of a CLOCK_REALTIME kernel are moved onto the canonical clock") {
  test::GpioChipEmulation chip;
  GpiodEdgeOptions o;
  o.chip = "gpiochip0";  // looked up by name, as a bench file may write it
  o.offset = 1;
  o.edges = EdgeRequest::rising;
  o.realtime_minus_monotonic = seconds(1700000000);
  GpiodEdgeSource src(o);
  CHECK(chip.event_flags == GPIOEVENT_REQUEST_RISING_EDGE);
  chip.push_event(1700000042ULL * kS + 5, true);
  src.poll(milliseconds(100));
  const auto edges = src.take_edges();
  REQUIRE(edges.size() == 1);
  CHECK(edges[0].canonical.ns() == static_cast<std::int64_t>(42 * kS + 5));
}

TEST_CASE("gpiod edges: v1 cannot see its kernel FIFO overflow; losses are unknown and a PPS train shows the gap") {
  test::GpioChipEmulation chip;
  GpiodEdgeOptions o;
  o.chip = "gpiochip0";
  o.offset = 2;
  o.edges = EdgeRequest::rising;
  o.expected_period = seconds(1);
  GpiodEdgeSource src(o);
  // 20 pulses while nobody reads: the kernel keeps 16 and drops 4.
  for (std::uint64_t k = 0; k < 20; ++k) {
    chip.push_event((200 + k) * kS, true);
  }
  REQUIRE(chip.dropped_by_kernel == 4);
  src.poll(milliseconds(100));
  CHECK(src.take_edges().size() == 16);
  chip.push_event(220 * kS, true);  // the next pulse, read in time
  src.poll(milliseconds(100));
  const auto edges = src.take_edges();
  REQUIRE(edges.size() == 1);
  CHECK(edges[0].canonical.ns() == static_cast<std::int64_t>(220 * kS));
  // The API has no counter: a count of 0 would claim nothing was lost.
  const EdgeLosses losses = src.losses();
  CHECK_FALSE(losses.count.has_value());
  CHECK_THAT(losses.unknown_because, Catch::Contains("libgpiod v1") && Catch::Contains("16 events"));
  // What can be seen: the 1 s train came back 5 s after its 16th pulse.
  CHECK(losses.train_gaps == chip.dropped_by_kernel);
}

TEST_CASE("gpiod output: a host-driven trigger pulse sets the line high then low at the scheduled times") {
  test::GpioChipEmulation chip;
  GpiodOutputLine line("/dev/gpiochip0", 5);
  CHECK(chip.handle_offset == 5);
  CHECK((chip.handle_flags & GPIOHANDLE_REQUEST_OUTPUT) != 0);
  ManualClock clock;
  clock.t = HostTime::from_ns(1000);
  HostPulseOutput out(line, clock);
  const auto id = out.schedule(HostTime::from_ns(1000) + milliseconds(10), milliseconds(5));
  CHECK(out.service().value() == HostTime::from_ns(1000) + milliseconds(10));  // not due yet
  CHECK(chip.values_set().empty());
  clock.t += milliseconds(10) + microseconds(30);  // the host woke 30 µs late
  out.service();
  CHECK(chip.values_set() == std::vector<int>{1});
  clock.t += milliseconds(5);
  out.service();
  CHECK(chip.values_set() == std::vector<int>{1, 0});
  const auto fired = out.take_fired();
  REQUIRE(fired.size() == 1);
  CHECK(fired[0].id == id);
  CHECK(fired[0].fired == HostTime::from_ns(1000) + milliseconds(10) + microseconds(30));
  CHECK(fired[0].width == milliseconds(5));
  CHECK_FALSE(fired[0].late);
}

TEST_CASE("gpiod output: a pulse due while the one before is still high waits for its fall and is reported late") {
  test::GpioChipEmulation chip;
  GpiodOutputLine line("/dev/gpiochip0", 5);
  ManualClock clock;
  HostPulseOutput out(line, clock);
  const HostTime t0 = HostTime::from_ns(1000);
  clock.t = t0;
  const auto first = out.schedule(t0 + milliseconds(10), milliseconds(5));
  const auto second = out.schedule(t0 + milliseconds(20), milliseconds(5));
  clock.t = t0 + milliseconds(22);                        // the host slept past both rises
  CHECK(out.service().value() == t0 + milliseconds(27));  // the first's fall, not the second's rise
  CHECK(chip.values_set() == std::vector<int>{1});
  clock.t = t0 + milliseconds(27);
  CHECK(out.service().value() == t0 + milliseconds(32));
  CHECK(chip.values_set() == std::vector<int>{1, 0, 1});
  clock.t = t0 + milliseconds(32);
  CHECK_FALSE(out.service().has_value());
  CHECK(chip.values_set() == std::vector<int>{1, 0, 1, 0});
  const auto fired = out.take_fired();
  REQUIRE(fired.size() == 2);
  CHECK(fired[0].id == first);
  CHECK(fired[0].width == milliseconds(5));
  CHECK(fired[1].id == second);
  CHECK(fired[1].fired == t0 + milliseconds(27));
  CHECK(fired[1].width == milliseconds(5));
  CHECK(fired[1].late);
}

TEST_CASE("trigger line: a bench's gpiod trigger drives each camera trigger pulse on the host line") {
  test::GpioChipEmulation chip;
  const auto bench = config::Bench::parse(
      config::ConfigNode::from_string("bench: host-trigger\ncamera: {driver: aravis, device: Fake_1, trigger: line0}\n"
                                      "trigger: {driver: gpiod, chip: gpiochip0, line: 6, set_latency_us: 80}\n",
                                      "host-trigger.yaml"));
  const auto open = drivers::pulse_output_registry().parse(bench.device("trigger"), bench);
  RealRuntime runtime;
  test::RuntimeOnlyContext context(runtime);
  auto output = open(context);  // the line and the pump that drives it
  CHECK(chip.handle_offset == 6);
  CHECK(output.device->name() == "gpiochip0:6");
  procedures::trigger_sync::TriggerSyncOptions options;
  options.triggers = 5;
  options.rate_hz = 50;
  options.width = milliseconds(2);
  int collected = 0;
  const HostTime started = runtime.now();
  std::vector<procedures::trigger_sync::TriggerFired> triggers;
  procedures::trigger_sync::fire_triggers(
      runtime, *output.device, options, triggers, [&] { ++collected; }, nullptr);
  CHECK(collected > 0);
  CHECK(chip.values_set() == std::vector<int>{1, 0, 1, 0, 1, 0, 1, 0, 1, 0});
  REQUIRE(triggers.size() == 5);
  for (std::size_t i = 0; i < triggers.size(); ++i) {
    CAPTURE(i);
    CHECK(triggers[i].reported);
    CHECK(triggers[i].uncertainty == microseconds(80));
    CHECK(started < triggers[i].fired);
    if (i > 0) {
      CHECK(triggers[i - 1].fired < triggers[i].fired);
    }
  }
  // Each pulse fired at its own time, 20 ms apart as punctually as the host's scheduling allows
  // (a loaded host wakes late; the stamps say when the line really moved): never a late burst,
  // which would also have overlapped the 2 ms pulses on the line above.
  CHECK(to_seconds(triggers.back().fired - triggers.front().fired) * 1e3 > 60.0);
  // A gpiod line is a real device: a simulated bench cannot have one.
  sim::SimWorld world(1);
  SimRuntime sim_runtime(world);
  test::RuntimeOnlyContext sim_context(sim_runtime);
  CHECK_THROWS_WITH(open(sim_context),
                    Catch::Contains("host-trigger.yaml:3") && Catch::Contains("gpiod line needs real devices"));
}

TEST_CASE("gpiod: a line the chip does not have is a device error") {
  test::GpioChipEmulation chip;
  GpiodEdgeOptions o;
  o.chip = "/dev/gpiochip0";
  o.offset = 42;
  CHECK_THROWS_AS(GpiodEdgeSource(o), DeviceError);
  CHECK_THROWS_AS(GpiodOutputLine("/dev/gpiochip0", 42), DeviceError);
}

int main(int argc, char** argv) {
  // The preload library must be in place before the process starts (umockdev-wrapper sets it).
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload == nullptr || std::strstr(preload, "libumockdev-preload") == nullptr) {
    std::puts("skipped: needs umockdev's preload library; run under umockdev-wrapper");
    return 77;
  }
  return Catch::Session().run(argc, argv);
}
