#include "housekeeping_tick.hpp"

#include "board_clock.hpp"
#include "registers.hpp"
#include "rig_timer.hpp"

namespace timerig::stm32f4 {
namespace {

uint32_t systick_input_hz([[maybe_unused]] uint32_t cpu_hz) {
#if defined(TIMERIG_QEMU)
  // Let SysTick count down freely for 5 ms of rig time and see how far it got.
  reg(base::SYSTICK, SysTick::RVR) = 0x00FF'FFFF;
  reg(base::SYSTICK, SysTick::CVR) = 0;
  reg(base::SYSTICK, SysTick::CSR) = systick_bits::CSR_ENABLE | systick_bits::CSR_CLKSOURCE_CPU;
  const uint32_t start = rig_timer_now();
  while (rig_timer_now() == start) {
  }
  const uint32_t t0 = rig_timer_now();
  const uint32_t c0 = reg(base::SYSTICK, SysTick::CVR);
  while (rig_timer_now() - t0 < 5'000) {
  }
  const uint32_t c1 = reg(base::SYSTICK, SysTick::CVR);
  const uint32_t t1 = rig_timer_now();
  reg(base::SYSTICK, SysTick::CSR) = 0;
  const uint32_t counted = (c0 - c1) & 0x00FF'FFFF;
  return static_cast<uint32_t>(uint64_t{counted} * kRigClockHz / (t1 - t0));
#else
  return cpu_hz;
#endif
}

}  // namespace

void housekeeping_tick_start(uint32_t hz, uint32_t cpu_hz) {
  const uint32_t input_hz = systick_input_hz(cpu_hz);
  uint32_t reload = input_hz / hz;
  if (reload < 2) reload = 2;
  if (reload > 0x0100'0000) reload = 0x0100'0000;
  reg(base::SYSTICK, SysTick::RVR) = reload - 1;
  reg(base::SYSTICK, SysTick::CVR) = 0;
  reg(base::SYSTICK, SysTick::CSR) =
      systick_bits::CSR_ENABLE | systick_bits::CSR_TICKINT | systick_bits::CSR_CLKSOURCE_CPU;
}

}  // namespace timerig::stm32f4
