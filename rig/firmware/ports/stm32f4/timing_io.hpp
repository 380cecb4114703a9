#pragma once
// Captures and compares on the rig clock, behind one interface with two implementations:
//   timing_io_board.cpp  TIM2 CH1/CH2 input capture (the counter is latched by hardware) and
//                        CH3/CH4 output compare (the pin is switched by hardware on the match)
//   timing_io_qemu.cpp   QEMU's netduinoplus2 has neither: edges arrive as EXTI interrupts and are
//                        stamped there; compares are checked by the main loop against the counter
// Both report through the same sinks, which the firmware routes into the core.

#include <stdint.h>

namespace timerig::stm32f4::timing_io {

struct Sinks {
  void* context = nullptr;
  /// A pulse's active edge happened at `at` and its inactive edge `width` ticks later.
  void (*pulse_fired)(void* context, uint8_t channel, uint32_t at, uint32_t width) = nullptr;
  /// An input edge (protocol::Edge value) at counter value `counter`.
  void (*captured)(void* context, uint8_t channel, uint8_t edge, uint32_t counter) = nullptr;
  /// At least `count` edges of an input were lost in the capture hardware (overwritten before they
  /// were read, or caught in both-edge mode with their direction unknown).
  void (*capture_lost)(void* context, uint8_t channel, uint32_t count) = nullptr;
};

void init(const Sinks& sinks);

/// The main loop's housekeeping tick (SysTick). Under QEMU it also bounds how long the loop sleeps
/// before it looks at an armed software compare again.
#if defined(TIMERIG_QEMU)
constexpr uint32_t kHousekeepingHz = 1000;
#else
constexpr uint32_t kHousekeepingHz = 100;
#endif

constexpr uint8_t kOutputs = 2;
constexpr uint8_t kInputs = 2;

bool arm_pulse(uint8_t channel, uint32_t at, uint32_t width, bool active_low);
void disarm_pulse(uint8_t channel);
uint32_t min_lead_ticks();

/// `edges`: protocol::Edge bitmask, 0 disables the input.
void configure_capture(uint8_t channel, uint8_t edges);

/// Main-loop work (the QEMU build's software compare); returns true while the loop must keep
/// spinning rather than sleep until the next interrupt (an edge due before the next housekeeping
/// tick could wake it).
bool service();

}  // namespace timerig::stm32f4::timing_io
