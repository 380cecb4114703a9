// The clock bring-up on a simulated RCC: crystal start-up, the PLL, the regulator's voltage scale,
// flash wait states and the clock switch, checked against each part's limits; and what happens on a
// board whose crystal never starts (HSE times out, the PLL runs from HSI, and the host is told).

#include <catch2/catch.hpp>

#include "board_clock.hpp"
#include "rig_timer.hpp"
#include "tests/board/register_addresses.hpp"
#include "tests/board/simulated_stm32.hpp"
#include "usart_link.hpp"

using namespace timerig::test::board;
using timerig::rig::protocol::ClockSource;
namespace stm32f4 = timerig::stm32f4;

namespace {
using namespace timerig::test::board::address;
constexpr std::uint32_t kHseon = 1U << 16;
constexpr std::uint32_t kPllsrcHse = 1U << 22;
}  // namespace

TEST_CASE("board clock: with its crystal each part runs its PLL plan inside the reference manual's limits") {
  for (const Part part : {Part::f405, Part::f411}) {
    const auto& plan = part == Part::f405 ? stm32f4::kF405Plan : stm32f4::kF411Plan;
    INFO((part == Part::f405 ? "STM32F405" : "STM32F411"));
    SimulatedStm32 sim(part);
    const stm32f4::ClockTree tree = stm32f4::clock_init(plan);
    CHECK(tree.source == ClockSource::crystal);
    CHECK(sim.hclk_hz() == Approx(plan.sysclk_hz));
    CHECK(tree.sysclk_hz == plan.sysclk_hz);
    CHECK(sim.apb2_hz() == Approx(tree.apb2_hz));
    CHECK(sim.apb1_hz() * (sim.apb1_hz() < sim.hclk_hz() ? 2 : 1) == Approx(tree.tim2_hz));
    CHECK((sim.peek(kRccPllcfgr) & kPllsrcHse) != 0);
    CHECK((sim.peek(kRccPllcfgr) & (1U << 29)) != 0);  // reserved bit kept at its reset value
    if (part == Part::f411) {
      CHECK(((sim.peek(kPwrCr) >> 14) & 0b11U) == 0b11U);  // scale 1: 96 MHz is above scale 2's 84
    }
    for (const auto& v : sim.violations()) FAIL_CHECK(v);
    CHECK(sim.cpu_time_ns() < 20e6);  // a crystal that starts in 2 ms is not waited on for long
  }
}

TEST_CASE("board clock: without a crystal HSE times out, the PLL runs from HSI, and the clock source says so") {
  for (const Part part : {Part::f405, Part::f411}) {
    const auto& plan = part == Part::f405 ? stm32f4::kF405Plan : stm32f4::kF411Plan;
    INFO((part == Part::f405 ? "STM32F405" : "STM32F411"));
    SimulatedStm32 sim(part);
    sim.crystal_present = false;
    stm32f4::ClockTree tree{};
    REQUIRE_NOTHROW(tree = stm32f4::clock_init(plan));  // it must not hang waiting for HSERDY
    CHECK(tree.source == ClockSource::internal_rc);
    // The timeout is 100 ms of CPU time, give or take the cost of one poll.
    CHECK(sim.cpu_time_ns() >= 100e6);
    CHECK(sim.cpu_time_ns() < 110e6);
    CHECK((sim.peek(kRccCr) & kHseon) == 0);           // the crystal oscillator is off again
    CHECK((sim.peek(kRccPllcfgr) & kPllsrcHse) == 0);  // PLL from HSI
    CHECK(sim.hclk_hz() == Approx(plan.sysclk_hz));    // same speed, so the same timer and baud
    for (const auto& v : sim.violations()) FAIL_CHECK(v);
    // The rig clock still counts 1 MHz and the link still runs at its baud rate.
    stm32f4::rig_timer_init(tree.tim2_hz);
    CHECK(sim.peek(kTim2Psc) + 1 == tree.tim2_hz / 1'000'000);
    stm32f4::usart_link::init(460'800, tree.apb2_hz);
    CHECK(sim.peek(kUsart1Brr) == (tree.apb2_hz + 230'400) / 460'800);
  }
}

TEST_CASE("board clock: a PLL that never locks leaves the board on HSI at 16 MHz, timer and link scaled to it") {
  SimulatedStm32 sim(Part::f405);
  sim.pll_locks = false;
  stm32f4::ClockTree tree{};
  REQUIRE_NOTHROW(tree = stm32f4::clock_init(stm32f4::kF405Plan));
  CHECK(tree.source == ClockSource::internal_rc_no_pll);
  CHECK(sim.hclk_hz() == Approx(16e6));
  CHECK(tree.tim2_hz == 16'000'000);
  CHECK(sim.apb1_hz() == Approx(16e6));
  stm32f4::rig_timer_init(tree.tim2_hz);
  CHECK(sim.peek(kTim2Psc) == 15);
  stm32f4::usart_link::init(460'800, tree.apb2_hz);
  CHECK(sim.peek(kUsart1Brr) == 35);  // 16 MHz / 35 * 16 = 457 kbaud: 0.8 % slow, inside a UART's margin
  for (const auto& v : sim.violations()) FAIL_CHECK(v);
}
