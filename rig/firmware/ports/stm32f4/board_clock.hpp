#pragma once
// The clock tree of each supported part, from an 8 MHz crystal (HSE). The rig clock is TIM2 at
// 1 MHz; its input clock is twice the APB1 clock whenever APB1 is divided (RM0090 §7.2).

#include <stdint.h>

namespace timerig::stm32f4 {

struct ClockPlan {
  uint32_t pll_m, pll_n, pll_p_bits, pll_q;  ///< PLLP field: 0 = /2, 1 = /4
  uint32_t sysclk_hz;
  uint32_t apb1_div_bits, apb2_div_bits;  ///< PPREx field: 0 = /1, 0b100 = /2, 0b101 = /4
  uint32_t apb2_hz;                       ///< USART1's clock
  uint32_t tim2_hz;                       ///< TIM2's input clock
  uint32_t flash_wait_states;
};

/// STM32F405/407: 168 MHz, APB1 42 MHz (TIM2 84 MHz), APB2 84 MHz.
constexpr ClockPlan kF405Plan{8, 336, 0, 7, 168'000'000, 0b101, 0b100, 84'000'000, 84'000'000, 5};
/// STM32F411: 96 MHz (USB-capable), APB1 48 MHz (TIM2 96 MHz), APB2 96 MHz.
constexpr ClockPlan kF411Plan{8, 384, 1, 8, 96'000'000, 0b100, 0, 96'000'000, 96'000'000, 3};

#if defined(TIMERIG_MCU_F411)
constexpr ClockPlan kClockPlan = kF411Plan;
#else
constexpr ClockPlan kClockPlan = kF405Plan;
#endif

constexpr uint32_t kRigClockHz = 1'000'000;

#if defined(TIMERIG_QEMU)
/// QEMU's netduinoplus2 clocks TIM2..5 at 1 GHz whatever RCC says, and does not emulate RCC.
constexpr uint32_t kTim2InputHz = 1'000'000'000;
constexpr uint32_t kSysclkHz = 168'000'000;
#else
constexpr uint32_t kTim2InputHz = kClockPlan.tim2_hz;
constexpr uint32_t kSysclkHz = kClockPlan.sysclk_hz;
#endif
constexpr uint32_t kTim2Prescaler = kTim2InputHz / kRigClockHz - 1;
static_assert(kTim2InputHz % kRigClockHz == 0, "TIM2 input clock must be a whole multiple of 1 MHz");
static_assert(kTim2Prescaler <= 0xFFFF, "PSC is 16 bits");

/// Brings up HSE and the PLL and switches SYSCLK to it (board build); the QEMU build returns at once,
/// because there the RCC reads 0 and a wait for PLLRDY would never end.
void clock_init();

}  // namespace timerig::stm32f4
