#include "rig_timer.hpp"

#include "board_clock.hpp"

namespace timerig::stm32f4 {

void rig_timer_init() {
  reg(base::RCC, Rcc::APB1ENR) |= rcc_bits::APB1ENR_TIM2EN;
  reg(base::TIM2, Tim::CR1) = 0;
  reg(base::TIM2, Tim::PSC) = kTim2Prescaler;
  reg(base::TIM2, Tim::ARR) = 0xFFFF'FFFF;
  // The prescaler is buffered on hardware and loads at the next update event: force one now.
  reg(base::TIM2, Tim::EGR) = tim_bits::EGR_UG;
  reg(base::TIM2, Tim::SR) = 0;
  reg(base::TIM2, Tim::CR1) = tim_bits::CR1_CEN;
}

}  // namespace timerig::stm32f4
