// The board's captures and compares: everything time-critical is done by TIM2 itself. A capture
// latches the counter on the pin's edge; a compare switches the pin on the counter match. The
// interrupt only collects the result, so its latency does not show in any stamp.

#include "pin_map.hpp"
#include "registers.hpp"
#include "rig_timer.hpp"
#include "timing_io.hpp"

namespace timerig::stm32f4::timing_io {
namespace {

using namespace tim_bits;

constexpr uint8_t kRising = 1;   // protocol::Edge::rising
constexpr uint8_t kFalling = 2;  // protocol::Edge::falling

enum class Phase : uint8_t { idle, before_active_edge, before_inactive_edge };

struct Output {
  volatile Phase phase = Phase::idle;
  uint32_t at = 0;
  uint32_t width = 0;
};

Sinks g_sinks;
Output g_outputs[kOutputs];
uint8_t g_input_edges[kInputs] = {};

volatile uint32_t& tim(Tim r) { return reg(base::TIM2, r); }

Tim ccr_of(unsigned tim_channel) { return static_cast<Tim>(static_cast<uint32_t>(Tim::CCR1) + 4 * tim_channel); }

/// Writes the 8-bit CCMR field of a TIM2 channel (0..3).
void set_ccmr(unsigned tim_channel, uint32_t field) {
  const Tim ccmr = tim_channel < 2 ? Tim::CCMR1 : Tim::CCMR2;
  const unsigned shift = 8 * (tim_channel % 2);
  tim(ccmr) = (tim(ccmr) & ~(0xFFu << shift)) | (field << shift);
}

void set_output_mode(unsigned tim_channel, uint32_t ocm) { set_ccmr(tim_channel, ocm); }

void route_pin_to_tim2(pins::Pin pin) {
  const unsigned n = pin.number;
  reg(base::GPIOA, Gpio::MODER) =
      (reg(base::GPIOA, Gpio::MODER) & ~(0b11u << (2 * n))) | (gpio_mode::ALTERNATE << (2 * n));
  const unsigned shift = (n % 8) * 4;
  reg(base::GPIOA, Gpio::AFRL) =
      (reg(base::GPIOA, Gpio::AFRL) & ~(0xFu << shift)) | (uint32_t{pin.alternate_function} << shift);
  reg(base::GPIOA, Gpio::OSPEEDR) |= 0b11u << (2 * n);
}

void on_compare(uint8_t channel) {
  const unsigned tc = pins::kOutputTimChannel[channel];
  Output& o = g_outputs[channel];
  if (o.phase == Phase::before_active_edge) {
    const uint32_t end = o.at + o.width;
    tim(ccr_of(tc)) = end;
    set_output_mode(tc, CCMR_OCM_INACTIVE);
    o.phase = Phase::before_inactive_edge;
    // A width shorter than this interrupt's latency has already passed: end the pulse now and say so.
    if (static_cast<int32_t>(rig_timer_now() - end) >= 0) {
      set_output_mode(tc, CCMR_OCM_FORCE_INACTIVE);
      o.width = rig_timer_now() - o.at;
    } else {
      return;
    }
  }
  tim(Tim::DIER) &= ~ccx(tc);
  o.phase = Phase::idle;
  if (g_sinks.pulse_fired != nullptr) g_sinks.pulse_fired(g_sinks.context, channel, o.at, o.width);
}

void on_capture(uint8_t channel) {
  const unsigned tc = pins::kInputTimChannel[channel];
  const uint32_t counter = tim(ccr_of(tc));  // reading CCRx clears CCxIF
  tim(Tim::SR) = ~ccx_overcapture(tc);       // an overwritten capture was lost in hardware
  uint8_t edge = g_input_edges[channel];
  if (edge == (kRising | kFalling)) {
    // Both edges captured: the pin's level now says which one it was (pulses are far longer
    // than this interrupt's latency).
    const bool high = (reg(base::GPIOA, Gpio::IDR) & (1u << pins::kInputs[channel].number)) != 0;
    edge = high ? kRising : kFalling;
  }
  if (g_sinks.captured != nullptr) g_sinks.captured(g_sinks.context, channel, edge, counter);
}

}  // namespace

void init(const Sinks& sinks) {
  g_sinks = sinks;
  reg(base::RCC, Rcc::AHB1ENR) |= rcc_bits::AHB1ENR_GPIOAEN;
  for (uint8_t ch = 0; ch < kOutputs; ++ch) {
    set_output_mode(pins::kOutputTimChannel[ch], CCMR_OCM_FORCE_INACTIVE);
    tim(Tim::CCER) |= ccer_enable(pins::kOutputTimChannel[ch]);
    route_pin_to_tim2(pins::kOutputs[ch]);
  }
  for (const auto& pin : pins::kInputs) route_pin_to_tim2(pin);
  nvic_enable(Irq::TIM2, 0x20);
}

bool arm_pulse(uint8_t channel, uint32_t at, uint32_t width, bool active_low) {
  if (channel >= kOutputs || width == 0) return false;
  const unsigned tc = pins::kOutputTimChannel[channel];
  tim(Tim::DIER) &= ~ccx(tc);
  set_output_mode(tc, CCMR_OCM_FORCE_INACTIVE);
  if (active_low) {
    tim(Tim::CCER) |= ccer_polarity(tc);
  } else {
    tim(Tim::CCER) &= ~ccer_polarity(tc);
  }
  Output& o = g_outputs[channel];
  o.at = at;
  o.width = width;
  o.phase = Phase::before_active_edge;
  tim(ccr_of(tc)) = at;
  set_output_mode(tc, CCMR_OCM_ACTIVE);
  tim(Tim::SR) = ~ccx(tc);
  tim(Tim::DIER) |= ccx(tc);
  return true;
}

void disarm_pulse(uint8_t channel) {
  if (channel >= kOutputs) return;
  const unsigned tc = pins::kOutputTimChannel[channel];
  tim(Tim::DIER) &= ~ccx(tc);
  set_output_mode(tc, CCMR_OCM_FORCE_INACTIVE);
  g_outputs[channel].phase = Phase::idle;
}

uint32_t min_lead_ticks() { return 10; }

void configure_capture(uint8_t channel, uint8_t edges) {
  if (channel >= kInputs) return;
  const unsigned tc = pins::kInputTimChannel[channel];
  tim(Tim::DIER) &= ~ccx(tc);
  tim(Tim::CCER) &= ~(ccer_enable(tc) | ccer_polarity(tc) | ccer_npolarity(tc));
  g_input_edges[channel] = edges & (kRising | kFalling);
  if (g_input_edges[channel] == 0) return;
  set_ccmr(tc, CCMR_CCS_INPUT_TI | CCMR_IC_FILTER_8);
  uint32_t polarity = 0;  // CCxP/CCxNP = 00 rising, 10 falling, 11 both (RM0090 §18.4.9)
  if (g_input_edges[channel] == kFalling) polarity = ccer_polarity(tc);
  if (g_input_edges[channel] == (kRising | kFalling)) polarity = ccer_polarity(tc) | ccer_npolarity(tc);
  tim(Tim::CCER) |= polarity | ccer_enable(tc);
  tim(Tim::SR) = ~(ccx(tc) | ccx_overcapture(tc));
  tim(Tim::DIER) |= ccx(tc);
}

bool service() { return false; }

}  // namespace timerig::stm32f4::timing_io

extern "C" void TIM2_IRQHandler() {
  using namespace timerig::stm32f4;
  const uint32_t pending = reg(base::TIM2, Tim::SR) & reg(base::TIM2, Tim::DIER);
  for (uint8_t ch = 0; ch < timing_io::kInputs; ++ch) {
    if ((pending & tim_bits::ccx(pins::kInputTimChannel[ch])) != 0) timing_io::on_capture(ch);
  }
  for (uint8_t ch = 0; ch < timing_io::kOutputs; ++ch) {
    const unsigned tc = pins::kOutputTimChannel[ch];
    if ((pending & tim_bits::ccx(tc)) != 0) {
      reg(base::TIM2, Tim::SR) = ~tim_bits::ccx(tc);
      timing_io::on_compare(ch);
    }
  }
}
