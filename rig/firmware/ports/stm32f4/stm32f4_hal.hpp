#pragma once
// The firmware core's HAL on the STM32F4: TIM2 as the rig clock, its channels (or, under QEMU, EXTI
// and a software compare) for inputs and outputs, USART1 for the link.

#include "rig/firmware/core/hal.hpp"

namespace timerig::stm32f4 {

class Stm32f4Hal final : public rig::firmware::Hal {
 public:
  /// Counts this boot (see boot_counter()); `clock_source` is what clock_init() achieved.
  explicit Stm32f4Hal(rig::protocol::ClockSource clock_source);

  uint32_t counter() override;
  void set_counter(uint32_t value) override;
  [[nodiscard]] uint32_t timer_hz() const override;
  [[nodiscard]] uint8_t counter_bits() const override { return 32; }

  [[nodiscard]] uint8_t output_channels() const override;
  bool arm_pulse(uint8_t channel, uint32_t at_counter, uint32_t width_ticks, bool active_low) override;
  void disarm_pulse(uint8_t channel) override;
  [[nodiscard]] uint32_t min_lead_ticks() const override;

  [[nodiscard]] uint8_t input_channels() const override;
  void configure_capture(uint8_t channel, uint8_t edges) override;

  void link_write(const uint8_t* data, size_t length) override;

  /// Kept in RAM that start-up does not clear, guarded by a magic word: a reset (watchdog, reset
  /// pin, SYSRESETREQ) increments it, a power-up starts it at 1.
  [[nodiscard]] uint32_t boot_counter() const override;
  /// "F4-" and the 96-bit unique device ID folded to 12 hex digits; "QEMU-F405" under QEMU, which
  /// does not model the ID registers.
  void serial(char out[rig::firmware::kSerialLength]) const override;
  [[nodiscard]] rig::protocol::ClockSource clock_source() const override { return clock_source_; }

 private:
  rig::protocol::ClockSource clock_source_;
};

}  // namespace timerig::stm32f4
