// Compares whose time has passed, or passes, while they are set up. TIM2 matches only when the
// counter reaches CCRx, so a compare armed after its time would fire a full wrap (71.6 minutes)
// later. The board must fire such a pulse at once and report the edge it achieved; a time reached
// in the middle of the setup must give exactly one edge, on time or reported late.

#include <catch2/catch.hpp>

#include "tests/board/board_fixture.hpp"

using namespace timerig::test::board;
namespace timing_io = timerig::stm32f4::timing_io;

namespace {

constexpr std::uint32_t kWidth = 300;

/// The one pulse an output pin made: its active and inactive edge in sim time.
struct PinPulse {
  bool found = false;
  std::uint64_t on = 0;
  std::uint64_t off = 0;
  std::size_t edges = 0;
};

PinPulse pin_pulse(const SimulatedStm32& sim, unsigned pin, bool active_low) {
  PinPulse p;
  const auto edges = driven_edges(sim, pin);
  p.edges = edges.size();
  if (edges.size() == 2 && edges[0].high != active_low && edges[1].high == active_low) {
    p.found = true;
    p.on = edges[0].at;
    p.off = edges[1].at;
  }
  return p;
}

}  // namespace

TEST_CASE("board TIM2: a pulse armed after its time fires at once and says so, never a counter wrap later") {
  for (const std::uint8_t channel : {std::uint8_t{0}, std::uint8_t{1}}) {
    for (const bool active_low : {false, true}) {
      for (const std::uint32_t passed_by : {1U, 7U, 1000U, 1'000'000U}) {
        INFO("output " << int{channel} << (active_low ? " active low" : " active high") << ", armed " << passed_by
                       << " ticks after its time");
        BoardFixture f;
        f.sim.advance_to_counter(5'000'000);
        const std::uint32_t armed_at = f.sim.counter();
        const std::uint32_t at = armed_at - passed_by;
        REQUIRE(timing_io::arm_pulse(channel, at, kWidth, active_low));
        f.sim.advance(10'000);
        const PinPulse p = pin_pulse(f.sim, kOutputPin[channel], active_low);
        REQUIRE(p.found);
        CHECK(p.on == armed_at);  // at once
        CHECK(p.off - p.on == kWidth);
        const auto reports = f.fired_on(channel);
        REQUIRE(reports.size() == 1);
        CHECK(reports[0].at == armed_at);  // the achieved edge, after the requested one: late
        CHECK(reports[0].at != at);
        CHECK(reports[0].width == kWidth);
        f.sim.advance(kWrap);
        CHECK(f.fired.size() == 1);
        CHECK(driven_edges(f.sim, kOutputPin[channel]).size() == 2);
        CHECK(f.sim.violations().empty());
      }
    }
  }
}

TEST_CASE("board TIM2: the counter reaching the compare time during any access of the setup gives one edge") {
  // Each register access takes one tick, so the requested time falls on every access of arm_pulse in
  // turn, and of the interrupt's setup of the inactive edge (its latency sweeping the same way).
  for (const std::uint8_t channel : {std::uint8_t{0}, std::uint8_t{1}}) {
    std::size_t arm_accesses = 0;
    {
      BoardFixture f;
      f.sim.ticks_per_access = 1;
      f.sim.advance_to_counter(10'000);
      f.sim.reset_access_count();
      timing_io::arm_pulse(channel, f.sim.counter() + 1000, kWidth, false);
      arm_accesses = f.sim.main_accesses();
    }
    for (std::uint32_t ahead = 0; ahead <= arm_accesses + 2; ++ahead) {
      for (const std::uint32_t latency : {0U, 290U, 295U, 298U, 299U, 300U, 301U, 303U, 306U}) {
        INFO("output " << int{channel} << ", compare time " << ahead << " ticks after arm_pulse began (" << arm_accesses
                       << " accesses), interrupt latency " << latency);
        BoardFixture f;
        f.sim.ticks_per_access = 1;
        f.sim.interrupt_latency_ticks = latency;
        f.sim.advance_to_counter(10'000);
        const std::uint32_t at = f.sim.counter() + ahead;
        REQUIRE(timing_io::arm_pulse(channel, at, kWidth, false));
        f.sim.advance(5'000);
        const PinPulse p = pin_pulse(f.sim, kOutputPin[channel], false);
        INFO(p.edges << " pin edges");
        REQUIRE(p.found);
        const auto reports = f.fired_on(channel);
        REQUIRE(reports.size() == 1);
        const auto& r = reports[0];
        CHECK(static_cast<std::int32_t>(r.at - at) >= 0);  // never before its time
        if (r.at == at) {
          CHECK(p.on == at);  // reported on time: the hardware switched it at that very tick
        }
        // The report is the pin's own edges, to the one access the edge and the counter read are apart.
        CHECK(r.at - static_cast<std::uint32_t>(p.on) <= 1);
        CHECK(static_cast<std::int64_t>(p.off - p.on) - static_cast<std::int64_t>(r.width) >= -1);
        CHECK(static_cast<std::int64_t>(p.off - p.on) - static_cast<std::int64_t>(r.width) <= 1);
        CHECK(r.width >= kWidth);  // a pulse never comes out short
        f.sim.advance(kWrap);
        CHECK(f.fired.size() == 1);
        CHECK(driven_edges(f.sim, kOutputPin[channel]).size() == 2);
        CHECK(f.sim.violations().empty());
      }
    }
  }
}
