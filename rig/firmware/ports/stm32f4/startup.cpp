// Reset entry and vector table for the STM32F4 (Cortex-M4F). The reset handler prepares the C++
// world by hand (there is no C runtime start-up here): it copies .data from flash, zeroes .bss,
// enables the FPU, runs static constructors and calls main().

#include <stdint.h>

#include "registers.hpp"

extern "C" {
// Linker-script symbols (stm32f4.ld).
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

int main();
void Reset_Handler();

void Default_Handler() {
  // An unexpected interrupt or a fault: stop here where a debugger shows it; the watchdog-free rig
  // is then reset by the host (the boot counter tells it so).
  while (true) {
  }
}

#define TIMERIG_WEAK_HANDLER(name) void name() __attribute__((weak, alias("Default_Handler")))
TIMERIG_WEAK_HANDLER(NMI_Handler);
TIMERIG_WEAK_HANDLER(HardFault_Handler);
TIMERIG_WEAK_HANDLER(MemManage_Handler);
TIMERIG_WEAK_HANDLER(BusFault_Handler);
TIMERIG_WEAK_HANDLER(UsageFault_Handler);
TIMERIG_WEAK_HANDLER(SVC_Handler);
TIMERIG_WEAK_HANDLER(DebugMon_Handler);
TIMERIG_WEAK_HANDLER(PendSV_Handler);
TIMERIG_WEAK_HANDLER(SysTick_Handler);
TIMERIG_WEAK_HANDLER(EXTI0_IRQHandler);
TIMERIG_WEAK_HANDLER(EXTI1_IRQHandler);
TIMERIG_WEAK_HANDLER(TIM2_IRQHandler);
TIMERIG_WEAK_HANDLER(USART1_IRQHandler);
#undef TIMERIG_WEAK_HANDLER
}

namespace {

using Handler = void (*)();
constexpr unsigned kExternalInterrupts = 82;  // STM32F405/407; the F411's 86 fit the same layout
                                              // for every vector this firmware uses.

struct VectorTable {
  uint32_t* initial_stack;
  Handler system[15];
  Handler external[kExternalInterrupts];
};

constexpr VectorTable make_vector_table() {
  VectorTable t{};
  t.initial_stack = &_estack;
  t.system[0] = Reset_Handler;
  t.system[1] = NMI_Handler;
  t.system[2] = HardFault_Handler;
  t.system[3] = MemManage_Handler;
  t.system[4] = BusFault_Handler;
  t.system[5] = UsageFault_Handler;
  t.system[10] = SVC_Handler;
  t.system[11] = DebugMon_Handler;
  t.system[13] = PendSV_Handler;
  t.system[14] = SysTick_Handler;
  for (auto& h : t.external) h = Default_Handler;
  using timerig::stm32f4::Irq;
  t.external[static_cast<unsigned>(Irq::EXTI0)] = EXTI0_IRQHandler;
  t.external[static_cast<unsigned>(Irq::EXTI1)] = EXTI1_IRQHandler;
  t.external[static_cast<unsigned>(Irq::TIM2)] = TIM2_IRQHandler;
  t.external[static_cast<unsigned>(Irq::USART1)] = USART1_IRQHandler;
  return t;
}

}  // namespace

__attribute__((section(".isr_vector"), used)) const VectorTable g_vector_table = make_vector_table();

extern "C" void Reset_Handler() {
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  // CP10/CP11 full access: the hard-float ABI may use FPU registers anywhere.
  using namespace timerig::stm32f4;
  reg(base::SCB, Scb::CPACR) |= (0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
  Default_Handler();
}
