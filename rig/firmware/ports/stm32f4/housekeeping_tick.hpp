#pragma once
// SysTick as the housekeeping tick: wakes the main loop at a fixed rate. Never a time source; every
// stamp comes from TIM2.

#include <stdint.h>

namespace timerig::stm32f4 {

/// Starts SysTick interrupting at `hz`. On the board its input is the CPU clock of the clock plan;
/// QEMU's netduinoplus2 clocks it differently from the F405's CPU clock, so the QEMU build first
/// measures its rate against TIM2 (which runs by then).
void housekeeping_tick_start(uint32_t hz);

}  // namespace timerig::stm32f4
