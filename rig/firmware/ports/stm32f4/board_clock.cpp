#include "board_clock.hpp"

#include "registers.hpp"

namespace timerig::stm32f4 {

void clock_init() {
#if !defined(TIMERIG_QEMU)
  using namespace rcc_bits;
  constexpr ClockPlan p = kClockPlan;
  reg(base::RCC, Rcc::CR) |= CR_HSEON;
  while ((reg(base::RCC, Rcc::CR) & CR_HSERDY) == 0) {
  }
  // Wait states before the speed-up: the core must never run faster than the flash allows.
  reg(base::FLASH, Flash::ACR) =
      flash_bits::ACR_PRFTEN | flash_bits::ACR_ICEN | flash_bits::ACR_DCEN | p.flash_wait_states;
  reg(base::RCC, Rcc::PLLCFGR) = p.pll_m | (p.pll_n << 6) | (p.pll_p_bits << 16) | PLLCFGR_PLLSRC_HSE | (p.pll_q << 24);
  reg(base::RCC, Rcc::CFGR) = (p.apb1_div_bits << CFGR_PPRE1_SHIFT) | (p.apb2_div_bits << CFGR_PPRE2_SHIFT);
  reg(base::RCC, Rcc::CR) |= CR_PLLON;
  while ((reg(base::RCC, Rcc::CR) & CR_PLLRDY) == 0) {
  }
  reg(base::RCC, Rcc::CFGR) |= CFGR_SW_PLL;
  while ((reg(base::RCC, Rcc::CFGR) & CFGR_SWS_MASK) != CFGR_SWS_PLL) {
  }
#endif
}

}  // namespace timerig::stm32f4
