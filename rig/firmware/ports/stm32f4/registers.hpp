#pragma once
// The STM32F405/407/411 registers this port touches, with the reference manual's names (RM0090,
// RM0383). No vendor SDK: each peripheral is a base address plus register offsets, and the bits are
// constexpr masks named after their fields. Only what the port needs is listed.

#include <stdint.h>

namespace timerig::stm32f4 {

/// A memory-mapped 32-bit register at `base + offset`.
inline volatile uint32_t& reg(uintptr_t base, uint32_t offset) {
  return *reinterpret_cast<volatile uint32_t*>(base + offset);
}

namespace base {
constexpr uintptr_t TIM2 = 0x4000'0000;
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
constexpr uint32_t CR_HSEON = 1u << 16;
constexpr uint32_t CR_HSERDY = 1u << 17;
constexpr uint32_t CR_PLLON = 1u << 24;
constexpr uint32_t CR_PLLRDY = 1u << 25;
constexpr uint32_t PLLCFGR_PLLSRC_HSE = 1u << 22;
constexpr uint32_t CFGR_SW_PLL = 0b10u;
constexpr uint32_t CFGR_SWS_MASK = 0b11u << 2;
constexpr uint32_t CFGR_SWS_PLL = 0b10u << 2;
constexpr uint32_t CFGR_PPRE1_SHIFT = 10;  // APB1 prescaler: 0b100 = /2, 0b101 = /4
constexpr uint32_t CFGR_PPRE2_SHIFT = 13;  // APB2 prescaler
constexpr uint32_t AHB1ENR_GPIOAEN = 1u << 0;
constexpr uint32_t APB1ENR_TIM2EN = 1u << 0;
constexpr uint32_t APB2ENR_USART1EN = 1u << 4;
constexpr uint32_t APB2ENR_SYSCFGEN = 1u << 14;
}  // namespace rcc_bits

/// FLASH interface (RM0090 §3.9).
enum class Flash : uint32_t { ACR = 0x00 };
namespace flash_bits {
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
inline volatile uint32_t& reg(uintptr_t b, Offset offset) {
  return reg(b, static_cast<uint32_t>(offset));
}

inline void nvic_enable(Irq irq, uint8_t priority) {
  const auto n = static_cast<uint32_t>(irq);
  *reinterpret_cast<volatile uint8_t*>(base::NVIC_IPR + n) = priority;
  reg(base::NVIC_ISER, (n / 32) * 4) = 1u << (n % 32);
}

}  // namespace timerig::stm32f4
