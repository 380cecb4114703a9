#pragma once
// The clock tree of each supported part, from an 8 MHz crystal (HSE), with a fallback to the
// internal 16 MHz RC oscillator (HSI) when the crystal does not start. The rig clock is TIM2 at
// 1 MHz; its input clock is twice the APB1 clock whenever APB1 is divided (RM0090 7.2).

#include <stdint.h>

#include "rig/protocol/messages.hpp"

namespace timerig::stm32f4 {

struct ClockPlan {
  uint32_t pll_m, pll_n, pll_p_bits, pll_q;  ///< from the 8 MHz crystal; PLLP field: 0 = /2, 1 = /4
  uint32_t sysclk_hz;
  uint32_t apb1_div_bits, apb2_div_bits;  ///< PPREx field: 0 = /1, 0b100 = /2, 0b101 = /4
  uint32_t apb2_hz;                       ///< USART1's clock
  uint32_t tim2_hz;                       ///< TIM2's input clock
  uint32_t flash_wait_states;
  /// PWR_CR.VOS for this speed (RM0090 5.4.1, RM0383 5.4.1), and whether the part has to be told:
  /// the F405 resets to scale 1, the F411 to scale 2, which stops at 84 MHz.
  uint32_t vos_bits, vos_mask;
  bool wait_vos_ready;
};

/// STM32F405/407: 168 MHz, APB1 42 MHz (TIM2 84 MHz), APB2 84 MHz, scale 1 (VOS = 1).
constexpr ClockPlan kF405Plan{8,          336,        0, 7,        168'000'000, 0b101, 0b100,
                              84'000'000, 84'000'000, 5, 1u << 14, 1u << 14,    false};
/// STM32F411: 96 MHz (USB-capable), APB1 48 MHz (TIM2 96 MHz), APB2 96 MHz, scale 1 (VOS = 11).
constexpr ClockPlan kF411Plan{8,          384,        1, 8,           96'000'000,  0b100, 0,
                              96'000'000, 96'000'000, 3, 0b11u << 14, 0b11u << 14, true};

#if defined(TIMERIG_MCU_F411)
constexpr ClockPlan kClockPlan = kF411Plan;
#else
constexpr ClockPlan kClockPlan = kF405Plan;
#endif

constexpr uint32_t kRigClockHz = 1'000'000;
constexpr uint32_t kHseHz = 8'000'000;
constexpr uint32_t kHsiHz = 16'000'000;
/// How long the crystal may take to start (ST's HSE_STARTUP_TIMEOUT); a board without one falls
/// back to HSI after this.
constexpr uint32_t kHseStartupTimeoutUs = 100'000;
/// PLL lock, regulator and clock-switch waits (microseconds); each is far beyond the datasheet's.
constexpr uint32_t kPllLockTimeoutUs = 2'000;
constexpr uint32_t kSwitchTimeoutUs = 2'000;

/// The clocks the board ended up with.
struct ClockTree {
  rig::protocol::ClockSource source;
  uint32_t sysclk_hz;
  uint32_t tim2_hz;  ///< TIM2's input clock
  uint32_t apb2_hz;  ///< USART1's clock
};

/// The prescaler that divides TIM2's input clock down to the rig clock.
constexpr uint32_t tim2_prescaler(uint32_t tim2_input_hz) { return tim2_input_hz / kRigClockHz - 1; }
static_assert(kF405Plan.tim2_hz % kRigClockHz == 0 && kF411Plan.tim2_hz % kRigClockHz == 0 && kHsiHz % kRigClockHz == 0,
              "TIM2's input clock must be a whole multiple of 1 MHz");

#if defined(TIMERIG_QEMU)
/// QEMU's netduinoplus2 clocks TIM2..5 at 1 GHz whatever RCC says, and does not emulate RCC.
constexpr ClockTree kQemuClocks{rig::protocol::ClockSource::emulated, 168'000'000, 1'000'000'000, 84'000'000};
static_assert(tim2_prescaler(kQemuClocks.tim2_hz) <= 0xFFFF, "PSC is 16 bits");
#endif

/// Brings up the crystal and the PLL and switches SYSCLK to it. Without a crystal (no HSERDY within
/// kHseStartupTimeoutUs) the PLL runs from HSI at the same speed; should the PLL not lock either,
/// the CPU stays on HSI at 16 MHz. Every wait is bounded; the result says which it is. The QEMU build
/// returns kQemuClocks at once: there the RCC reads 0 and no wait would ever end.
ClockTree clock_init(const ClockPlan& plan = kClockPlan);

}  // namespace timerig::stm32f4
