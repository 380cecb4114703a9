#include "rig_timer.hpp"

#include "board_clock.hpp"

namespace timerig::stm32f4 {

void rig_timer_init(uint32_t tim2_input_hz) {
  reg(base::RCC, Rcc::APB1ENR) |= rcc_bits::APB1ENR_TIM2EN;
  (void)static_cast<uint32_t>(reg(base::RCC, Rcc::APB1ENR));  // two bus cycles before TIM2 answers (errata 2.1.13)
  reg(base::TIM2, Tim::CR1) = 0;
  reg(base::TIM2, Tim::PSC) = tim2_prescaler(tim2_input_hz);
  reg(base::TIM2, Tim::ARR) = 0xFFFF'FFFF;
  // The prescaler is buffered on hardware and loads at the next update event: force one now.
  reg(base::TIM2, Tim::EGR) = tim_bits::EGR_UG;
  reg(base::TIM2, Tim::SR) = 0;
  reg(base::TIM2, Tim::CR1) = tim_bits::CR1_CEN;
}

}  // namespace timerig::stm32f4
