#pragma once
// Where the rig's signals are on the STM32F4 package. All four timing signals sit on TIM2 so that
// captures and compares share one counter, the rig clock. README "Rig firmware: wiring" shows the same
// table for the bench.
//
//   signal          pin    function                 pull       QEMU netduinoplus2
//   PPS in          PA0    TIM2_CH1 capture (AF1)   down       EXTI0, qtest syscfg gpio-in 0
//   photodiode in   PA1    TIM2_CH2 capture (AF1)   down       EXTI1, qtest syscfg gpio-in 1
//   LED out         PA2    TIM2_CH3 compare (AF1)   -          compare polled in software, no pin
//   trigger out     PA3    TIM2_CH4 compare (AF1)   -          compare polled in software, no pin
//   link TX         PA9    USART1_TX (AF7)          -          -serial chardev 0
//   link RX         PA10   USART1_RX (AF7)          up         -serial chardev 0
//
// The inputs' pull-downs (about 40 kOhm) keep an unconnected input quiet; an open-collector source
// needs its own pull-up, which overrides them. The outputs are not driven at all until their first
// pulse (only then is their inactive level known), so the device's own pull sets its idle level.

#include <stdint.h>

#include "registers.hpp"

namespace timerig::stm32f4::pins {

struct Pin {
  uint8_t number;  ///< pin within GPIOA
  uint8_t alternate_function;
  uint8_t pull;  ///< gpio_pull
};

constexpr Pin kPpsIn{0, 1, gpio_pull::DOWN};
constexpr Pin kPhotodiodeIn{1, 1, gpio_pull::DOWN};
constexpr Pin kLedOut{2, 1, gpio_pull::NONE};
constexpr Pin kTriggerOut{3, 1, gpio_pull::NONE};
constexpr Pin kLinkTx{9, 7, gpio_pull::NONE};
constexpr Pin kLinkRx{10, 7, gpio_pull::UP};  // an unplugged bridge reads as an idle line, not noise

/// Input channels in protocol order, and the TIM2 channel (0-based) each one captures on.
constexpr Pin kInputs[] = {kPpsIn, kPhotodiodeIn};
constexpr unsigned kInputTimChannel[] = {0, 1};
/// Output channels in protocol order (0 = LED, 1 = trigger), and their TIM2 compare channel.
constexpr Pin kOutputs[] = {kLedOut, kTriggerOut};
constexpr unsigned kOutputTimChannel[] = {2, 3};

#if defined(TIMERIG_LINK_BAUD)
/// A build for a slower link (the QEMU image with a 19200-baud link that the edge-flood test uses).
constexpr uint32_t kLinkBaud = TIMERIG_LINK_BAUD;
#elif defined(TIMERIG_QEMU)
/// QEMU's USART ignores BRR; the QEMU build paces its output at this rate (usart_link.hpp), the
/// common USB-UART default, so that its link has a real link's wire time.
constexpr uint32_t kLinkBaud = 115'200;
#else
constexpr uint32_t kLinkBaud = 460'800;
#endif

}  // namespace timerig::stm32f4::pins
