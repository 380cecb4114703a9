// The board's captures and compares: everything time-critical is done by TIM2 itself. A capture
// latches the counter on the pin's edge; a compare switches the pin on the counter match. The
// interrupt only collects the result, so its latency does not show in any stamp.
//
// The main loop (arm_pulse, disarm_pulse, configure_capture) and the TIM2 interrupt both update
// DIER, CCER and CCMR1/2 by read-modify-write, and the LED (CH3) and trigger (CH4) share CCMR2: the
// main loop makes its updates with the TIM2 interrupt masked, so neither side's write is lost. An
// edge whose time has passed by the time its compare is set up (an arm that came late, a width
// shorter than the interrupt latency) is forced at once and reported as achieved, never left for the
// counter to come round again 71.6 minutes later.

#include "pin_map.hpp"
#include "registers.hpp"
#include "rig_timer.hpp"
#include "timing_io.hpp"

namespace timerig::stm32f4::timing_io {
namespace {

using namespace tim_bits;

constexpr uint8_t kRising = 1;   // protocol::Edge::rising
constexpr uint8_t kFalling = 2;  // protocol::Edge::falling
constexpr uint8_t kBoth = kRising | kFalling;

enum class Phase : uint8_t { idle, waiting_active_edge, waiting_inactive_edge };

struct Output {
  Phase phase = Phase::idle;
  uint32_t at = 0;  ///< the active edge: as requested until it happened, then as achieved
  uint32_t width = 0;
  bool active_low = false;
  bool driven = false;  ///< the pin shows the compare output (from the first arm on)
};

struct Input {
  uint8_t edges = 0;
  /// Both edges: the hardware does not say which one it caught. Edges alternate, so the direction
  /// follows from the level after the last one, known once read from a quiet pin.
  bool level_high = false;
  bool level_known = false;
};

Sinks g_sinks;
Output g_outputs[kOutputs];
Input g_inputs[kInputs];

decltype(auto) tim(Tim r) { return reg(base::TIM2, r); }
decltype(auto) gpioa(Gpio r) { return reg(base::GPIOA, r); }

Tim ccr_of(unsigned tim_channel) { return static_cast<Tim>(static_cast<uint32_t>(Tim::CCR1) + 4 * tim_channel); }

bool reached(uint32_t now, uint32_t target) { return static_cast<int32_t>(now - target) >= 0; }

/// Writes the 8-bit CCMR field of a TIM2 channel (0..3).
void set_ccmr(unsigned tim_channel, uint32_t field) {
  const Tim ccmr = tim_channel < 2 ? Tim::CCMR1 : Tim::CCMR2;
  const unsigned shift = 8 * (tim_channel % 2);
  tim(ccmr) = (tim(ccmr) & ~(0xFFu << shift)) | (field << shift);
}

void set_output_mode(unsigned tim_channel, uint32_t ocm) { set_ccmr(tim_channel, ocm); }

void set_pin_mode(pins::Pin pin, uint32_t mode) {
  const unsigned shift = 2 * pin.number;
  gpioa(Gpio::MODER) = (gpioa(Gpio::MODER) & ~(0b11u << shift)) | (mode << shift);
}

/// Selects the pin's alternate function, pull and speed; its mode is set separately.
void prepare_pin(pins::Pin pin) {
  const unsigned n = pin.number;
  const auto afr = n < 8 ? Gpio::AFRL : Gpio::AFRH;
  const unsigned shift = (n % 8) * 4;
  gpioa(afr) = (gpioa(afr) & ~(0xFu << shift)) | (uint32_t{pin.alternate_function} << shift);
  gpioa(Gpio::PUPDR) = (gpioa(Gpio::PUPDR) & ~(0b11u << (2 * n))) | (uint32_t{pin.pull} << (2 * n));
  gpioa(Gpio::OSPEEDR) |= 0b11u << (2 * n);
}

bool pin_high(pins::Pin pin) { return (gpioa(Gpio::IDR) & (1u << pin.number)) != 0; }

void report_lost(uint8_t channel, uint32_t count) {
  if (g_sinks.capture_lost != nullptr) g_sinks.capture_lost(g_sinks.context, channel, count);
}

/// Where an edge ended up: still waiting for its compare, or done at `at`.
struct Switch {
  bool pending;
  uint32_t at;
};

/// Sets output `channel`'s compare to switch its pin to `to_active` when the counter reaches
/// `target` (the pin is at the other level now). Should the counter reach the target while this
/// runs, the pin tells whether the match switched it (on time) or whether the target had passed
/// first; then the edge is forced now. Runs where the TIM2 interrupt cannot intervene.
Switch switch_at(uint8_t channel, uint32_t target, bool to_active) {
  const unsigned tc = pins::kOutputTimChannel[channel];
  const uint32_t on_match = to_active ? CCMR_OCM_ACTIVE : CCMR_OCM_INACTIVE;
  const uint32_t forced = to_active ? CCMR_OCM_FORCE_ACTIVE : CCMR_OCM_FORCE_INACTIVE;
  tim(ccr_of(tc)) = target;
  tim(Tim::SR) = ~ccx(tc);
  if (reached(rig_timer_now(), target)) {
    set_output_mode(tc, forced);
    return {false, rig_timer_now()};
  }
  set_output_mode(tc, on_match);
  if (!reached(rig_timer_now(), target)) {
    return {true, target};
  }
  const bool pin_active = pin_high(pins::kOutputs[channel]) != g_outputs[channel].active_low;
  if (pin_active == to_active) {
    return {false, target};
  }
  set_output_mode(tc, forced);
  return {false, rig_timer_now()};
}

void finish(uint8_t channel, uint32_t end) {
  Output& o = g_outputs[channel];
  tim(Tim::DIER) &= ~ccx(pins::kOutputTimChannel[channel]);
  o.phase = Phase::idle;
  if (g_sinks.pulse_fired != nullptr) g_sinks.pulse_fired(g_sinks.context, channel, o.at, end - o.at);
}

/// The pin is active since `o.at`: end the pulse `width` later.
void schedule_inactive_edge(uint8_t channel) {
  Output& o = g_outputs[channel];
  const Switch s = switch_at(channel, o.at + o.width, false);
  if (s.pending) {
    o.phase = Phase::waiting_inactive_edge;
    return;
  }
  finish(channel, s.at);
}

/// The pin is inactive: start the pulse at `o.at`.
void schedule_active_edge(uint8_t channel) {
  Output& o = g_outputs[channel];
  const Switch s = switch_at(channel, o.at, true);
  if (s.pending) {
    o.phase = Phase::waiting_active_edge;
    return;
  }
  o.at = s.at;  // late: a pulse keeps its width from where it really began
  schedule_inactive_edge(channel);
}

void on_compare(uint8_t channel) {
  Output& o = g_outputs[channel];
  switch (o.phase) {
    case Phase::waiting_active_edge:
      schedule_inactive_edge(channel);  // the match switched the pin at o.at
      break;
    case Phase::waiting_inactive_edge:
      finish(channel, o.at + o.width);
      break;
    case Phase::idle:
      tim(Tim::DIER) &= ~ccx(pins::kOutputTimChannel[channel]);  // nothing armed: a stale request
      break;
  }
}

/// Reads the level of a both-edge input while it is quiet. The input filter (8 samples of the timer
/// clock) delays a capture behind the pin, so the flag is looked at only after two more counter
/// reads (each at least 4 timer clocks): a capture flagged by then may have changed the pin around
/// the read, and the level stays unknown until the next quiet read.
void read_level(uint8_t channel) {
  Input& in = g_inputs[channel];
  const unsigned tc = pins::kInputTimChannel[channel];
  in.level_high = pin_high(pins::kInputs[channel]);
  (void)rig_timer_now();
  (void)rig_timer_now();
  in.level_known = (tim(Tim::SR) & ccx(tc)) == 0;
}

void on_capture(uint8_t channel) {
  Input& in = g_inputs[channel];
  const unsigned tc = pins::kInputTimChannel[channel];
  const uint32_t counter = tim(ccr_of(tc));  // reading CCRx clears CCxIF
  // The overcapture flag after the data (RM0090 18.3.5), so that one in between is not missed.
  if ((tim(Tim::SR) & ccx_overcapture(tc)) != 0) {
    tim(Tim::SR) = ~ccx_overcapture(tc);
    report_lost(channel, 1);  // at least the one overwritten
    in.level_known = false;   // an unknown number of edges: the direction is lost too
  }
  uint8_t edge = in.edges;
  if (edge == kBoth) {
    if (!in.level_known) {
      report_lost(channel, 1);  // this one, of unknown direction
      read_level(channel);
      return;
    }
    edge = in.level_high ? kFalling : kRising;
    in.level_high = !in.level_high;
  }
  if (g_sinks.captured != nullptr) g_sinks.captured(g_sinks.context, channel, edge, counter);
}

}  // namespace

void init(const Sinks& sinks) {
  g_sinks = sinks;
  for (Output& o : g_outputs) o = Output{};
  for (Input& in : g_inputs) in = Input{};
  reg(base::RCC, Rcc::AHB1ENR) |= rcc_bits::AHB1ENR_GPIOAEN;
  (void)static_cast<uint32_t>(reg(base::RCC, Rcc::AHB1ENR));  // two bus cycles before GPIOA answers
  for (uint8_t ch = 0; ch < kOutputs; ++ch) {
    const unsigned tc = pins::kOutputTimChannel[ch];
    set_output_mode(tc, CCMR_OCM_FORCE_INACTIVE);
    tim(Tim::CCER) |= ccer_enable(tc);
    // The pin stays an undriven input (its reset state) until the first pulse says which level is
    // inactive: an active-low device would otherwise see its active level from boot.
    prepare_pin(pins::kOutputs[ch]);
  }
  for (const auto& pin : pins::kInputs) {
    prepare_pin(pin);
    set_pin_mode(pin, gpio_mode::ALTERNATE);
  }
  nvic_enable(Irq::TIM2, kTim2Priority);
}

bool arm_pulse(uint8_t channel, uint32_t at, uint32_t width, bool active_low) {
  if (channel >= kOutputs || width == 0) return false;
  const unsigned tc = pins::kOutputTimChannel[channel];
  InterruptMask mask(kTim2Priority);
  Output& o = g_outputs[channel];
  tim(Tim::DIER) &= ~ccx(tc);
  o.phase = Phase::idle;
  set_output_mode(tc, CCMR_OCM_FORCE_INACTIVE);
  if (active_low) {
    tim(Tim::CCER) |= ccer_polarity(tc);
  } else {
    tim(Tim::CCER) &= ~ccer_polarity(tc);
  }
  if (!o.driven) {
    set_pin_mode(pins::kOutputs[channel], gpio_mode::ALTERNATE);  // now driven, at the inactive level
    o.driven = true;
  }
  o.at = at;
  o.width = width;
  o.active_low = active_low;
  tim(Tim::DIER) |= ccx(tc);
  schedule_active_edge(channel);
  return true;
}

void disarm_pulse(uint8_t channel) {
  if (channel >= kOutputs) return;
  const unsigned tc = pins::kOutputTimChannel[channel];
  InterruptMask mask(kTim2Priority);
  tim(Tim::DIER) &= ~ccx(tc);
  set_output_mode(tc, CCMR_OCM_FORCE_INACTIVE);
  g_outputs[channel].phase = Phase::idle;
}

uint32_t min_lead_ticks() { return 10; }

void configure_capture(uint8_t channel, uint8_t edges) {
  if (channel >= kInputs) return;
  const unsigned tc = pins::kInputTimChannel[channel];
  InterruptMask mask(kTim2Priority);
  Input& in = g_inputs[channel];
  tim(Tim::DIER) &= ~ccx(tc);
  // CCxS may only be written with the channel off (RM0090 18.4.7).
  tim(Tim::CCER) &= ~(ccer_enable(tc) | ccer_polarity(tc) | ccer_npolarity(tc));
  in.edges = edges & kBoth;
  in.level_known = false;
  if (in.edges == 0) return;
  set_ccmr(tc, CCMR_CCS_INPUT_TI | CCMR_IC_FILTER_8);
  uint32_t polarity = 0;  // CCxNP:CCxP = 00 rising, 01 falling, 11 both (RM0090 18.4.9)
  if (in.edges == kFalling) polarity = ccer_polarity(tc);
  if (in.edges == kBoth) polarity = ccer_polarity(tc) | ccer_npolarity(tc);
  tim(Tim::CCER) |= polarity | ccer_enable(tc);
  tim(Tim::SR) = ~(ccx(tc) | ccx_overcapture(tc));
  if (in.edges == kBoth) read_level(channel);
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
