#pragma once
// SysTick as the housekeeping tick: wakes the main loop at a fixed rate. Never a time source; every
// stamp comes from TIM2.

#include <stdint.h>

namespace timerig::stm32f4 {

/// Starts SysTick interrupting at `hz`. On the board its input is the CPU clock (`cpu_hz`, what
/// clock_init() achieved); QEMU's netduinoplus2 clocks it differently from the F405's CPU clock, so
/// the QEMU build first measures its rate against TIM2 (which runs by then).
void housekeeping_tick_start(uint32_t hz, uint32_t cpu_hz);

}  // namespace timerig::stm32f4
