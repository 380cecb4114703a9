#pragma once
// The STM32F405/407/411 registers this port touches, with the reference manual's names (RM0090,
// RM0383). No vendor SDK: each peripheral is a base address plus register offsets, and the bits are
// constexpr masks named after their fields. Only what the port needs is listed.
//
// The host build of the board code (TIMERIG_SIMULATED_REGISTERS, for its tests) sends every
// register access, interrupt mask and wait-for-interrupt to the register file a test installs
// (simulated_registers.hpp) instead of to memory; the MCU build is plain volatile accesses.

#include <stdint.h>

#if defined(TIMERIG_SIMULATED_REGISTERS)
#include "simulated_registers.hpp"
#endif

namespace timerig::stm32f4 {

#if defined(TIMERIG_SIMULATED_REGISTERS)
inline simulated::Register reg(uintptr_t base, uint32_t offset) { return simulated::Register{base + offset}; }
inline void write_byte(uintptr_t address, uint8_t value) { simulated::installed().write8(address, value); }
#else
/// A memory-mapped 32-bit register at `base + offset`.
inline volatile uint32_t& reg(uintptr_t base, uint32_t offset) {
  return *reinterpret_cast<volatile uint32_t*>(base + offset);
}
/// A byte-wide register (the NVIC's priority bytes).
inline void write_byte(uintptr_t address, uint8_t value) { *reinterpret_cast<volatile uint8_t*>(address) = value; }
#endif

namespace base {
constexpr uintptr_t TIM2 = 0x4000'0000;
constexpr uintptr_t PWR = 0x4000'7000;
constexpr uintptr_t USART1 = 0x4001'1000;
constexpr uintptr_t SYSCFG = 0x4001'3800;
constexpr uintptr_t EXTI = 0x4001'3C00;
constexpr uintptr_t GPIOA = 0x4002'0000;
constexpr uintptr_t RCC = 0x4002'3800;
constexpr uintptr_t FLASH = 0x4002'3C00;
constexpr uintptr_t SYSTICK = 0xE000'E010;
constexpr uintptr_t NVIC_ISER = 0xE000'E100;
constexpr uintptr_t NVIC_IPR = 0xE000'E400;
constexpr uintptr_t SCB = 0xE000'ED00;
}  // namespace base

/// RCC register offsets (RM0090 §7.3).
enum class Rcc : uint32_t { CR = 0x00, PLLCFGR = 0x04, CFGR = 0x08, AHB1ENR = 0x30, APB1ENR = 0x40, APB2ENR = 0x44 };
namespace rcc_bits {
constexpr uint32_t CR_HSION = 1u << 0;
constexpr uint32_t CR_HSIRDY = 1u << 1;
constexpr uint32_t CR_HSEON = 1u << 16;
constexpr uint32_t CR_HSERDY = 1u << 17;
constexpr uint32_t CR_CSSON = 1u << 19;
constexpr uint32_t CR_PLLON = 1u << 24;
constexpr uint32_t CR_PLLRDY = 1u << 25;
/// PLLM 5:0, PLLN 14:6, PLLP 17:16, PLLSRC 22, PLLQ 27:24; the bits between are reserved and keep
/// their reset values (RCC_PLLCFGR resets to 0x2400 3010, reserved bit 29 set).
constexpr uint32_t PLLCFGR_FIELDS = 0x3Fu | (0x1FFu << 6) | (0b11u << 16) | (1u << 22) | (0xFu << 24);
constexpr uint32_t PLLCFGR_PLLSRC_HSE = 1u << 22;
constexpr uint32_t CFGR_SW_MASK = 0b11u;
constexpr uint32_t CFGR_SW_PLL = 0b10u;
constexpr uint32_t CFGR_SWS_MASK = 0b11u << 2;
constexpr uint32_t CFGR_SWS_HSI = 0b00u << 2;
constexpr uint32_t CFGR_SWS_PLL = 0b10u << 2;
constexpr uint32_t CFGR_HPRE_MASK = 0xFu << 4;
constexpr uint32_t CFGR_PPRE1_SHIFT = 10;  // APB1 prescaler: 0b100 = /2, 0b101 = /4
constexpr uint32_t CFGR_PPRE2_SHIFT = 13;  // APB2 prescaler
constexpr uint32_t CFGR_PPRE_MASK = (0b111u << CFGR_PPRE1_SHIFT) | (0b111u << CFGR_PPRE2_SHIFT);
constexpr uint32_t AHB1ENR_GPIOAEN = 1u << 0;
constexpr uint32_t APB1ENR_TIM2EN = 1u << 0;
constexpr uint32_t APB1ENR_PWREN = 1u << 28;
constexpr uint32_t APB2ENR_USART1EN = 1u << 4;
constexpr uint32_t APB2ENR_SYSCFGEN = 1u << 14;
}  // namespace rcc_bits

/// Power controller (RM0090 §5.4, RM0383 §5.4): the regulator's voltage scale.
enum class Pwr : uint32_t { CR = 0x00, CSR = 0x04 };
namespace pwr_bits {
constexpr uint32_t CSR_VOSRDY = 1u << 14;
}  // namespace pwr_bits

/// FLASH interface (RM0090 §3.9).
enum class Flash : uint32_t { ACR = 0x00 };
namespace flash_bits {
constexpr uint32_t ACR_LATENCY_MASK = 0xFu;  // 3 bits on the F405, 4 on the F411
constexpr uint32_t ACR_PRFTEN = 1u << 8;
constexpr uint32_t ACR_ICEN = 1u << 9;
constexpr uint32_t ACR_DCEN = 1u << 10;
}  // namespace flash_bits

/// GPIO port registers (RM0090 §8.4).
enum class Gpio : uint32_t {
  MODER = 0x00,
  OTYPER = 0x04,
  OSPEEDR = 0x08,
  PUPDR = 0x0C,
  IDR = 0x10,
  ODR = 0x14,
  BSRR = 0x18,
  AFRL = 0x20,
  AFRH = 0x24
};
namespace gpio_mode {
constexpr uint32_t INPUT = 0b00;
constexpr uint32_t OUTPUT = 0b01;
constexpr uint32_t ALTERNATE = 0b10;
}  // namespace gpio_mode
/// GPIOx_PUPDR, two bits a pin.
namespace gpio_pull {
constexpr uint32_t NONE = 0b00;
constexpr uint32_t UP = 0b01;
constexpr uint32_t DOWN = 0b10;
}  // namespace gpio_pull

/// General-purpose timer TIM2..TIM5 (RM0090 §18.4).
enum class Tim : uint32_t {
  CR1 = 0x00,
  DIER = 0x0C,
  SR = 0x10,
  EGR = 0x14,
  CCMR1 = 0x18,
  CCMR2 = 0x1C,
  CCER = 0x20,
  CNT = 0x24,
  PSC = 0x28,
  ARR = 0x2C,
  CCR1 = 0x34,
  CCR2 = 0x38,
  CCR3 = 0x3C,
  CCR4 = 0x40
};
namespace tim_bits {
constexpr uint32_t CR1_CEN = 1u << 0;
constexpr uint32_t EGR_UG = 1u << 0;
/// DIER.CCxIE and SR.CCxIF share bit positions 1..4 for channels 1..4.
constexpr uint32_t ccx(unsigned channel) { return 1u << (channel + 1); }
/// SR.CCxOF: a capture was overwritten before it was read.
constexpr uint32_t ccx_overcapture(unsigned channel) { return 1u << (channel + 9); }
/// CCMR field for channel 0..3: 8 bits each, CCMR1 holds channels 1-2, CCMR2 channels 3-4.
constexpr uint32_t CCMR_CCS_INPUT_TI = 0b01;         // CCxS = 01: capture from its own TIx input
constexpr uint32_t CCMR_IC_FILTER_8 = 0b0011u << 4;  // ICxF: 8 samples at fCK_INT
constexpr uint32_t CCMR_OCM_ACTIVE = 0b001u << 4;    // OCxM: set active on match
constexpr uint32_t CCMR_OCM_INACTIVE = 0b010u << 4;  // OCxM: set inactive on match
constexpr uint32_t CCMR_OCM_FORCE_INACTIVE = 0b100u << 4;
constexpr uint32_t CCMR_OCM_FORCE_ACTIVE = 0b101u << 4;
constexpr uint32_t CCMR_OCM_MASK = 0b111u << 4;
/// CCER: 4 bits per channel: CCxE, CCxP, -, CCxNP.
constexpr uint32_t ccer_enable(unsigned channel) { return 1u << (channel * 4); }
constexpr uint32_t ccer_polarity(unsigned channel) { return 1u << (channel * 4 + 1); }
constexpr uint32_t ccer_npolarity(unsigned channel) { return 1u << (channel * 4 + 3); }
}  // namespace tim_bits

/// USART (RM0090 §30.6).
enum class Usart : uint32_t { SR = 0x00, DR = 0x04, BRR = 0x08, CR1 = 0x0C, CR2 = 0x10, CR3 = 0x14 };
namespace usart_bits {
constexpr uint32_t SR_ORE = 1u << 3;
constexpr uint32_t SR_RXNE = 1u << 5;
constexpr uint32_t SR_TXE = 1u << 7;
constexpr uint32_t CR1_RE = 1u << 2;
constexpr uint32_t CR1_TE = 1u << 3;
constexpr uint32_t CR1_RXNEIE = 1u << 5;
constexpr uint32_t CR1_TXEIE = 1u << 7;
constexpr uint32_t CR1_UE = 1u << 13;
}  // namespace usart_bits

/// SYSCFG external interrupt routing (RM0090 §9.2).
enum class Syscfg : uint32_t { EXTICR1 = 0x08 };

/// EXTI (RM0090 §12.3).
enum class Exti : uint32_t { IMR = 0x00, RTSR = 0x08, FTSR = 0x0C, PR = 0x14 };

/// SysTick (ARMv7-M ARM §B3.3).
enum class SysTick : uint32_t { CSR = 0x00, RVR = 0x04, CVR = 0x08 };
namespace systick_bits {
constexpr uint32_t COUNTER_MASK = 0x00FF'FFFF;  // 24 bits
constexpr uint32_t CSR_ENABLE = 1u << 0;
constexpr uint32_t CSR_TICKINT = 1u << 1;
constexpr uint32_t CSR_CLKSOURCE_CPU = 1u << 2;
}  // namespace systick_bits

/// System control block: vector table offset, and the AIRCR for a software reset.
enum class Scb : uint32_t { VTOR = 0x08, AIRCR = 0x0C, CPACR = 0x88 };
constexpr uint32_t AIRCR_SYSRESETREQ = (0x05FAu << 16) | (1u << 2);

/// Interrupt numbers (position in the vector table after the 16 system exceptions; RM0090 table 61).
enum class Irq : uint32_t { EXTI0 = 6, EXTI1 = 7, TIM2 = 28, USART1 = 37 };

/// Keeps the compiler from moving memory accesses across this point (ring buffers shared with
/// interrupts publish their index only after the data).
inline void compiler_barrier() { asm volatile("" ::: "memory"); }

template <class Offset>
inline decltype(auto) reg(uintptr_t b, Offset offset) {
  return reg(b, static_cast<uint32_t>(offset));
}

/// Interrupt priorities (the upper four bits count on the STM32F4; lower values preempt higher). The
/// USART receive interrupt stamps bytes and must never wait behind the timer's.
constexpr uint8_t kUsartPriority = 0x10;
constexpr uint8_t kTim2Priority = 0x20;

inline void nvic_enable(Irq irq, uint8_t priority) {
  const auto n = static_cast<uint32_t>(irq);
  write_byte(base::NVIC_IPR + n, priority);
  reg(base::NVIC_ISER, (n / 32) * 4) = 1u << (n % 32);
}

/// Masks the interrupts of `priority` and below for its lifetime (BASEPRI), leaving more urgent ones
/// running: the main loop's read-modify-write of a register an interrupt handler also writes is one
/// step for that handler. Nests: BASEPRI_MAX only ever raises the mask.
class InterruptMask {
 public:
  explicit InterruptMask(uint8_t priority) {
#if defined(TIMERIG_SIMULATED_REGISTERS)
    previous_ = simulated::installed().raise_mask(priority);
#else
    asm volatile("mrs %0, basepri" : "=r"(previous_));
    asm volatile("msr basepri_max, %0\n isb" ::"r"(uint32_t{priority}) : "memory");
#endif
  }
  ~InterruptMask() {
#if defined(TIMERIG_SIMULATED_REGISTERS)
    simulated::installed().restore_mask(previous_);
#else
    asm volatile("msr basepri, %0\n isb" ::"r"(previous_) : "memory");
#endif
  }
  InterruptMask(const InterruptMask&) = delete;
  InterruptMask& operator=(const InterruptMask&) = delete;

 private:
  uint32_t previous_ = 0;
};

/// Sleeps until an interrupt is pending (WFI).
inline void wait_for_interrupt() {
#if defined(TIMERIG_SIMULATED_REGISTERS)
  simulated::installed().wait_for_interrupt();
#else
  asm volatile("wfi" ::: "memory");
#endif
}

}  // namespace timerig::stm32f4
