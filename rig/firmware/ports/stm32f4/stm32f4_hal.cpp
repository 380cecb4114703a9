#include "stm32f4_hal.hpp"

#include "board_clock.hpp"
#include "pin_map.hpp"
#include "rig_timer.hpp"
#include "timing_io.hpp"
#include "usart_link.hpp"

namespace timerig::stm32f4 {
namespace {

constexpr uint32_t kBootMagic = 0x7193'B007;

struct BootRecord {
  uint32_t magic;
  uint32_t count;
};
__attribute__((section(".noinit"))) BootRecord g_boot_record;

}  // namespace

Stm32f4Hal::Stm32f4Hal(rig::protocol::ClockSource clock_source) : clock_source_(clock_source) {
  if (g_boot_record.magic != kBootMagic) {
    g_boot_record.magic = kBootMagic;
    g_boot_record.count = 0;
  }
  g_boot_record.count = g_boot_record.count + 1;
}

uint32_t Stm32f4Hal::counter() { return rig_timer_now(); }
void Stm32f4Hal::set_counter(uint32_t value) { rig_timer_set(value); }
uint32_t Stm32f4Hal::timer_hz() const { return kRigClockHz; }

uint8_t Stm32f4Hal::output_channels() const { return timing_io::kOutputs; }
bool Stm32f4Hal::arm_pulse(uint8_t channel, uint32_t at_counter, uint32_t width_ticks, bool active_low) {
  return timing_io::arm_pulse(channel, at_counter, width_ticks, active_low);
}
void Stm32f4Hal::disarm_pulse(uint8_t channel) { timing_io::disarm_pulse(channel); }
uint32_t Stm32f4Hal::min_lead_ticks() const { return timing_io::min_lead_ticks(); }

uint8_t Stm32f4Hal::input_channels() const { return timing_io::kInputs; }
void Stm32f4Hal::configure_capture(uint8_t channel, uint8_t edges) { timing_io::configure_capture(channel, edges); }

void Stm32f4Hal::link_write(const uint8_t* data, size_t length) { usart_link::write(data, length); }

uint32_t Stm32f4Hal::boot_counter() const { return g_boot_record.count; }

void Stm32f4Hal::serial(char out[rig::firmware::kSerialLength]) const {
  for (size_t i = 0; i < rig::firmware::kSerialLength; ++i) out[i] = 0;
#if defined(TIMERIG_QEMU)
  const char name[] = "QEMU-F405";
  for (size_t i = 0; i + 1 < sizeof name; ++i) out[i] = name[i];
#else
  // RM0090 §39.1: the unique device ID, three words at 0x1FFF7A10.
  const auto* uid = reinterpret_cast<const volatile uint32_t*>(0x1FFF'7A10);
  uint64_t folded = (uint64_t{uid[0] ^ uid[2]} << 16) ^ uid[1];
  out[0] = 'F';
  out[1] = '4';
  out[2] = '-';
  constexpr char kHex[] = "0123456789ABCDEF";
  for (int i = 0; i < 12; ++i) out[3 + i] = kHex[(folded >> (4 * (11 - i))) & 0xF];
#endif
}

}  // namespace timerig::stm32f4
