// Input capture and the pins themselves. TIM2 latches the counter on an input edge; when a second
// edge comes before the interrupt has read the first, the hardware overwrites it and raises CCxOF:
// that loss must be reported. In both-edge mode the hardware does not say which edge it caught, and
// a pin level read by the interrupt comes too late for a short pulse. And the pins: pulls on the
// inputs, outputs never driven to their active level before they are first armed.

#include <catch2/catch.hpp>

#include "tests/board/board_fixture.hpp"
#include "tests/board/register_addresses.hpp"

using namespace timerig::test::board;
namespace timing_io = timerig::stm32f4::timing_io;

namespace {
using timerig::test::board::address::kGpioaPupdr;
constexpr std::uint8_t kRising = 1;
constexpr std::uint8_t kFalling = 2;
constexpr std::uint8_t kBoth = 3;
}  // namespace

TEST_CASE("board TIM2: a capture overwritten before the interrupt read it is reported lost") {
  BoardFixture f;
  timing_io::configure_capture(0, kRising);
  f.sim.interrupt_latency_ticks = 100;  // the interrupt is held off (a longer handler runs first)
  f.sim.advance_to_counter(1000);
  f.sim.drive_input(kInputPin[0], true);
  f.sim.drive_input(kInputPin[0], false, 10);
  f.sim.drive_input(kInputPin[0], true, 20);
  f.sim.drive_input(kInputPin[0], false, 30);
  f.sim.advance(1000);
  REQUIRE(f.captured.size() == 1);
  CHECK(f.captured[0].counter == 1020);  // the capture register keeps the latest edge, exactly
  CHECK(f.captured[0].edge == kRising);
  CHECK(f.lost[0] >= 1);  // the one it overwrote
  // A clean edge afterwards is captured and costs nothing more.
  const std::uint32_t lost = f.lost[0];
  f.sim.advance_to_counter(5000);
  f.sim.drive_input(kInputPin[0], true);
  f.sim.advance(1000);
  REQUIRE(f.captured.size() == 2);
  CHECK(f.captured[1].counter == 5000);
  CHECK(f.lost[0] == lost);
  CHECK(f.sim.violations().empty());
}

TEST_CASE("board TIM2: both-edge captures keep their direction, also for a pulse that ends while the interrupt runs") {
  // The interrupt starts 3 ticks after the rising edge and each register access takes a tick; the
  // falling edge comes w ticks after the rising one, before, during or after the handler's reads.
  for (std::uint32_t w = 1; w <= 14; ++w) {
    INFO("pulse width " << w << " ticks");
    BoardFixture f;
    timing_io::configure_capture(1, kBoth);
    f.sim.ticks_per_access = 1;
    f.sim.interrupt_latency_ticks = 3;
    f.sim.advance_to_counter(2000);
    f.sim.drive_input(kInputPin[1], true);
    f.sim.drive_input(kInputPin[1], false, w);
    f.sim.advance(500);
    // Every edge is either reported with its true direction and stamp, or counted lost.
    int right = 0;
    for (const auto& c : f.captured) {
      INFO("captured " << (c.edge == kRising ? "rising" : "falling") << " at " << c.counter);
      const bool is_rising = c.counter == 2000 && c.edge == kRising;
      const bool is_falling = c.counter == 2000 + w && c.edge == kFalling;
      CHECK((is_rising || is_falling));
      right += is_rising || is_falling ? 1 : 0;
    }
    CHECK(right + static_cast<int>(f.lost[1]) >= 2);
    // And the next pulse, well apart, is read right whatever happened before.
    const std::size_t before = f.captured.size();
    f.sim.advance_to_counter(10'000);
    f.sim.drive_input(kInputPin[1], true);
    f.sim.drive_input(kInputPin[1], false, 500);
    f.sim.advance(2000);
    REQUIRE(f.captured.size() == before + 2);
    CHECK(f.captured[before].edge == kRising);
    CHECK(f.captured[before].counter == 10'000);
    CHECK(f.captured[before + 1].edge == kFalling);
    CHECK(f.captured[before + 1].counter == 10'500);
    CHECK(f.sim.violations().empty());
  }
}

TEST_CASE("board pins: inputs pulled down, outputs undriven until first armed, then idle at their inactive level") {
  BoardFixture f;
  const std::uint32_t pupdr = f.sim.peek(kGpioaPupdr);
  CHECK(((pupdr >> (2 * kInputPin[0])) & 0b11U) == 0b10U);  // pull-down: an open input reads low, no edges
  CHECK(((pupdr >> (2 * kInputPin[1])) & 0b11U) == 0b10U);
  CHECK(f.sim.pin_level(kInputPin[0]) == PinLevel::low);
  // From reset until the first pulse tells the polarity, an output drives nothing (an active-low
  // device's pull-up keeps it inactive).
  CHECK(f.sim.pin_level(kOutputPin[0]) == PinLevel::floating);
  CHECK(f.sim.pin_level(kOutputPin[1]) == PinLevel::floating);
  f.sim.advance_to_counter(500);
  REQUIRE(timing_io::arm_pulse(0, 1000, 100, /*active_low=*/true));
  REQUIRE(timing_io::arm_pulse(1, 2000, 100, /*active_low=*/false));
  CHECK(f.sim.pin_level(kOutputPin[0]) == PinLevel::high);  // inactive for active-low
  CHECK(f.sim.pin_level(kOutputPin[1]) == PinLevel::low);
  f.sim.advance_to_counter(5000);
  const auto low = driven_edges(f.sim, kOutputPin[0]);
  REQUIRE(low.size() == 2);
  CHECK((!low[0].high && low[0].at == 1000 && low[1].high && low[1].at == 1100));
  const auto high = driven_edges(f.sim, kOutputPin[1]);
  REQUIRE(high.size() == 2);
  CHECK((high[0].high && high[0].at == 2000 && !high[1].high && high[1].at == 2100));
  // The first driven level of each was its inactive one: never an active level before the pulse.
  for (const unsigned pin : kOutputPin) {
    const auto& history = f.sim.pin_history(pin);
    REQUIRE(!history.empty());
    CHECK(history.front().level == (pin == kOutputPin[0] ? PinLevel::high : PinLevel::low));
    CHECK(history.front().at == 500);
  }
  timing_io::disarm_pulse(0);
  CHECK(f.sim.pin_level(kOutputPin[0]) == PinLevel::high);
  CHECK(f.sim.violations().empty());
}
