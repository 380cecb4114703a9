#pragma once
// TIM2 as the rig clock: a 32-bit up-counter at 1 MHz that never stops or reloads (ARR = 2^32 - 1),
// so it wraps every 71.6 minutes and the core extends it to 64 bits. Captures and compares on its
// four channels share this one counter.

#include <stdint.h>

#include "registers.hpp"

namespace timerig::stm32f4 {

/// Starts TIM2 counting at 1 MHz from `tim2_input_hz` (ClockTree::tim2_hz).
void rig_timer_init(uint32_t tim2_input_hz);

inline uint32_t rig_timer_now() { return reg(base::TIM2, Tim::CNT); }

/// Loads the counter (test hook: start close to the wrap).
inline void rig_timer_set(uint32_t value) { reg(base::TIM2, Tim::CNT) = value; }

}  // namespace timerig::stm32f4
