// The rig firmware on the STM32F4 (board build and QEMU build alike): the portable core over this
// port's HAL, fed from a main loop that sleeps until the next interrupt whenever nothing waits.

#include "board_clock.hpp"
#include "housekeeping_tick.hpp"
#include "pin_map.hpp"
#include "registers.hpp"
#include "rig/firmware/core/firmware_core.hpp"
#include "rig_timer.hpp"
#include "stm32f4_hal.hpp"
#include "timing_io.hpp"
#include "usart_link.hpp"

#ifndef TIMERIG_FW_VERSION_MAJOR
#define TIMERIG_FW_VERSION_MAJOR 0
#define TIMERIG_FW_VERSION_MINOR 0
#define TIMERIG_FW_VERSION_PATCH 0
#endif

using namespace timerig::stm32f4;
using timerig::rig::firmware::FirmwareCore;

namespace {

volatile uint32_t g_housekeeping_ticks = 0;

void fired(void* core, uint8_t channel, uint32_t at, uint32_t width) {
  static_cast<FirmwareCore*>(core)->on_pulse_fired(channel, at, width);
}

void captured(void* core, uint8_t channel, uint8_t edge, uint32_t counter) {
  static_cast<FirmwareCore*>(core)->on_capture(channel, edge, counter);
}

void capture_lost(void* core, uint8_t channel, uint32_t count) {
  static_cast<FirmwareCore*>(core)->on_capture_lost(channel, count);
}

/// Between two checks of a spinning main loop under QEMU (a compare due within two housekeeping
/// ticks): every read of an emulated peripheral takes QEMU's global lock, and a loop that does
/// nothing but read the counter starves QEMU's I/O thread of it, which then delivers serial bytes
/// and qtest edges late or, on a loaded host, not at all. Some microseconds of plain instructions
/// let it in; the compare resolution stays well under the link's jitter. The board never spins.
void let_the_emulator_breathe() {
#if defined(TIMERIG_QEMU)
  for (int i = 0; i < 5000; ++i) asm volatile("");
#endif
}

}  // namespace

extern "C" void SysTick_Handler() { g_housekeeping_ticks = g_housekeeping_ticks + 1; }

int main() {
  const ClockTree clocks = clock_init();
  rig_timer_init(clocks.tim2_hz);
  static Stm32f4Hal hal(clocks.source);
  static FirmwareCore core(hal, {TIMERIG_FW_VERSION_MAJOR, TIMERIG_FW_VERSION_MINOR, TIMERIG_FW_VERSION_PATCH});
  timing_io::Sinks sinks;
  sinks.context = &core;
  sinks.pulse_fired = fired;
  sinks.captured = captured;
  sinks.capture_lost = capture_lost;
  timing_io::init(sinks);
  usart_link::init(pins::kLinkBaud, clocks.apb2_hz);
  // Housekeeping only: it wakes the main loop so the core's poll() reads the counter far more often
  // than the half wrap period (35.8 min) its extension needs, and (QEMU build) so an armed software
  // compare is looked at again.
  housekeeping_tick_start(timing_io::kHousekeepingHz, clocks.sysclk_hz);
  core.boot();

  while (true) {
    uint8_t chunk[64];
    uint32_t stamp = 0;
    size_t n = 0;
    while ((n = usart_link::read_chunk(chunk, sizeof chunk, stamp)) != 0) core.on_rx(chunk, n, stamp);
    timing_io::service();
    core.poll();
    // Asked again after poll(): it may just have armed the next pulse or queued a report.
    // Paced transmission keeps the QEMU build's loop awake too: a halted vCPU is woken by the host
    // only when the host gets round to it, and input edges that arrive meanwhile merge.
    const bool compare_due = timing_io::service();
    const bool sending = usart_link::service();
    const bool busy = compare_due || sending;
    if (busy) {
      let_the_emulator_breathe();
    } else {
      // Sleep until an interrupt; with interrupts masked around the check, one that arrives
      // between the check and the WFI still wakes it (WFI wakes on pending, masked or not).
      asm volatile("cpsid i" ::: "memory");
      if (!usart_link::rx_pending()) asm volatile("wfi");
      asm volatile("cpsie i" ::: "memory");
    }
  }
}
