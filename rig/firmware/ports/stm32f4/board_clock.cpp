#include "board_clock.hpp"

#include "registers.hpp"

namespace timerig::stm32f4 {

#if defined(TIMERIG_QEMU)

ClockTree clock_init(const ClockPlan& /*plan*/) { return kQemuClocks; }

#else

namespace {

using namespace rcc_bits;
using rig::protocol::ClockSource;

/// SysTick counting CPU cycles down from its top: the only clock that runs before TIM2 is set up.
/// Every wait below runs on HSI (16 MHz), so microseconds convert at 16 cycles each.
class CycleStopwatch {
 public:
  CycleStopwatch() {
    reg(base::SYSTICK, SysTick::CSR) = 0;
    reg(base::SYSTICK, SysTick::RVR) = systick_bits::COUNTER_MASK;
    reg(base::SYSTICK, SysTick::CVR) = 0;
    reg(base::SYSTICK, SysTick::CSR) = systick_bits::CSR_ENABLE | systick_bits::CSR_CLKSOURCE_CPU;
    start_ = reg(base::SYSTICK, SysTick::CVR);
  }
  ~CycleStopwatch() { reg(base::SYSTICK, SysTick::CSR) = 0; }
  CycleStopwatch(const CycleStopwatch&) = delete;
  CycleStopwatch& operator=(const CycleStopwatch&) = delete;

  /// Cycles since construction (the counter counts down and wraps after 2^24, over a second on HSI).
  uint32_t elapsed() { return (start_ - reg(base::SYSTICK, SysTick::CVR)) & systick_bits::COUNTER_MASK; }

 private:
  uint32_t start_ = 0;
};

/// Waits until `(register & mask) == value` for at most `timeout_us` on HSI; false on timeout.
template <class Offset>
bool wait_for(uintptr_t block, Offset offset, uint32_t mask, uint32_t value, uint32_t timeout_us) {
  CycleStopwatch stopwatch;
  const uint32_t limit = timeout_us * (kHsiHz / 1'000'000);
  while ((reg(block, offset) & mask) != value) {
    if (stopwatch.elapsed() >= limit) return false;
  }
  return true;
}

/// Enables a peripheral clock and reads the enable register back: the peripheral may not be
/// accessed for two bus cycles after its clock comes on (STM32F40x/41x errata 2.1.13).
void enable_clock(Rcc enable_register, uint32_t bit) {
  reg(base::RCC, enable_register) |= bit;
  (void)static_cast<uint32_t>(reg(base::RCC, enable_register));
}

/// Leaves the CPU on HSI with everything undivided and the PLL and HSE off, whatever ran before
/// (a bootloader may hand over on the PLL).
void run_on_hsi() {
  reg(base::RCC, Rcc::CR) |= CR_HSION;
  wait_for(base::RCC, Rcc::CR, CR_HSIRDY, CR_HSIRDY, kSwitchTimeoutUs);
  reg(base::RCC, Rcc::CFGR) &= ~(CFGR_SW_MASK | CFGR_HPRE_MASK | CFGR_PPRE_MASK);
  wait_for(base::RCC, Rcc::CFGR, CFGR_SWS_MASK, CFGR_SWS_HSI, kSwitchTimeoutUs);
  reg(base::RCC, Rcc::CR) &= ~(CR_PLLON | CR_HSEON | CR_CSSON);
  wait_for(base::RCC, Rcc::CR, CR_PLLRDY, 0, kPllLockTimeoutUs);
}

void set_flash_wait_states(uint32_t wait_states) {
  reg(base::FLASH, Flash::ACR) = flash_bits::ACR_PRFTEN | flash_bits::ACR_ICEN | flash_bits::ACR_DCEN | wait_states;
  // The new latency must be in effect before the clock speeds up (RM0090 3.5.1: read it back).
  while ((reg(base::FLASH, Flash::ACR) & flash_bits::ACR_LATENCY_MASK) != wait_states) {
  }
}

}  // namespace

ClockTree clock_init(const ClockPlan& p) {
  run_on_hsi();

  reg(base::RCC, Rcc::CR) |= CR_HSEON;
  const bool crystal = wait_for(base::RCC, Rcc::CR, CR_HSERDY, CR_HSERDY, kHseStartupTimeoutUs);
  if (!crystal) {
    // No crystal (or one that never starts): a late start must not feed the PLL behind our back.
    reg(base::RCC, Rcc::CR) &= ~CR_HSEON;
  }

  // The regulator's scale may only change with the PLL off; it takes effect when the PLL runs.
  enable_clock(Rcc::APB1ENR, APB1ENR_PWREN);
  reg(base::PWR, Pwr::CR) = (reg(base::PWR, Pwr::CR) & ~p.vos_mask) | p.vos_bits;

  // Wait states before the speed-up: the core must never run faster than the flash allows.
  set_flash_wait_states(p.flash_wait_states);
  // HSI through the PLL at the same speed: its input divider takes the PLL input to the same 1 MHz.
  const uint32_t pll_m = crystal ? p.pll_m : p.pll_m * (kHsiHz / kHseHz);
  reg(base::RCC, Rcc::PLLCFGR) = (reg(base::RCC, Rcc::PLLCFGR) & ~PLLCFGR_FIELDS) | pll_m | (p.pll_n << 6) |
                                 (p.pll_p_bits << 16) | (crystal ? PLLCFGR_PLLSRC_HSE : 0) | (p.pll_q << 24);
  reg(base::RCC, Rcc::CFGR) = (reg(base::RCC, Rcc::CFGR) & ~CFGR_PPRE_MASK) | (p.apb1_div_bits << CFGR_PPRE1_SHIFT) |
                              (p.apb2_div_bits << CFGR_PPRE2_SHIFT);
  reg(base::RCC, Rcc::CR) |= CR_PLLON;
  bool pll = wait_for(base::RCC, Rcc::CR, CR_PLLRDY, CR_PLLRDY, kPllLockTimeoutUs);
  if (pll && p.wait_vos_ready) {
    pll = wait_for(base::PWR, Pwr::CSR, pwr_bits::CSR_VOSRDY, pwr_bits::CSR_VOSRDY, kPllLockTimeoutUs);
  }
  if (pll) {
    reg(base::RCC, Rcc::CFGR) = (reg(base::RCC, Rcc::CFGR) & ~CFGR_SW_MASK) | CFGR_SW_PLL;
    pll = wait_for(base::RCC, Rcc::CFGR, CFGR_SWS_MASK, CFGR_SWS_PLL, kSwitchTimeoutUs);
  }
  if (!pll) {
    // Neither crystal nor PLL: the CPU, TIM2 and the USART all on HSI itself, undivided.
    run_on_hsi();
    set_flash_wait_states(0);
    return ClockTree{ClockSource::internal_rc_no_pll, kHsiHz, kHsiHz, kHsiHz};
  }
  return ClockTree{crystal ? ClockSource::crystal : ClockSource::internal_rc, p.sysclk_hz, p.tim2_hz, p.apb2_hz};
}

#endif

}  // namespace timerig::stm32f4
