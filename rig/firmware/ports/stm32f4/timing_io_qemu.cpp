// QEMU's netduinoplus2 models TIM2's counter but neither input capture nor compare matches, and no
// GPIO. So the QEMU build stamps input edges in their EXTI interrupt (the highest priority in the
// firmware, so the stamp is the interrupt's entry latency late) and checks armed compares in the
// main loop, reporting the counter value at which each edge was really produced. Edges are injected
// by the host through qtest on the SYSCFG's GPIO inputs (PA0 -> EXTI0, PA1 -> EXTI1).

#include "pin_map.hpp"
#include "registers.hpp"
#include "rig_timer.hpp"
#include "timing_io.hpp"

namespace timerig::stm32f4::timing_io {
namespace {

constexpr uint8_t kRising = 1;   // protocol::Edge::rising
constexpr uint8_t kFalling = 2;  // protocol::Edge::falling
constexpr Irq kExtiIrq[kInputs] = {Irq::EXTI0, Irq::EXTI1};

enum class Phase : uint8_t { idle, before_active_edge, before_inactive_edge };

struct Output {
  volatile Phase phase = Phase::idle;
  uint32_t at = 0;        ///< requested active edge
  uint32_t width = 0;     ///< requested width
  uint32_t fired_at = 0;  ///< achieved active edge
};

Sinks g_sinks;
Output g_outputs[kOutputs];
uint8_t g_input_edges[kInputs] = {};
/// With both edges enabled the EXTI does not say which one fired, and QEMU has no GPIO to read:
/// the line's level is tracked, starting low.
bool g_input_high[kInputs] = {};

/// How early the main loop starts spinning for a compare. QEMU delivers the 1 kHz housekeeping
/// tick irregularly on a loaded host (bunched, a fifth of the rate or less), so this is fifty
/// ticks, not one; a pulse requested the usual 100 ms ahead costs at most 50 ms of spinning.
constexpr uint32_t kSpinWindowTicks = 50'000;

bool reached(uint32_t now, uint32_t target) { return static_cast<int32_t>(now - target) >= 0; }

void on_exti(uint8_t channel) {
  const uint32_t stamp = rig_timer_now();
  const uint32_t line = 1u << pins::kInputs[channel].number;
  // QEMU pulses the interrupt on every level change of an unmasked line, also when the change is
  // not a selected edge; the pending bit tells a selected edge.
  if ((reg(base::EXTI, Exti::PR) & line) == 0) return;
  reg(base::EXTI, Exti::PR) = line;
  uint8_t edge = g_input_edges[channel];
  if (edge == (kRising | kFalling)) {
    g_input_high[channel] = !g_input_high[channel];
    edge = g_input_high[channel] ? kRising : kFalling;
  }
  if (g_sinks.captured != nullptr) g_sinks.captured(g_sinks.context, channel, edge, stamp);
}

}  // namespace

void init(const Sinks& sinks) {
  g_sinks = sinks;
  reg(base::RCC, Rcc::APB2ENR) |= rcc_bits::APB2ENR_SYSCFGEN;
  // EXTICR1 = 0: lines 0 and 1 come from port A (PA0, PA1).
  reg(base::SYSCFG, Syscfg::EXTICR1) = 0;
  for (const Irq irq : kExtiIrq) nvic_enable(irq, 0x00);
}

bool arm_pulse(uint8_t channel, uint32_t at, uint32_t width, bool /*active_low: no pin*/) {
  if (channel >= kOutputs || width == 0) return false;
  Output& o = g_outputs[channel];
  o.phase = Phase::idle;
  o.at = at;
  o.width = width;
  compiler_barrier();
  o.phase = Phase::before_active_edge;
  return true;
}

void disarm_pulse(uint8_t channel) {
  if (channel < kOutputs) g_outputs[channel].phase = Phase::idle;
}

uint32_t min_lead_ticks() { return 100; }

void configure_capture(uint8_t channel, uint8_t edges) {
  if (channel >= kInputs) return;
  const uint32_t line = 1u << pins::kInputs[channel].number;
  g_input_edges[channel] = edges & (kRising | kFalling);
  g_input_high[channel] = false;
  auto set = [line](Exti r, bool on) {
    if (on) {
      reg(base::EXTI, r) |= line;
    } else {
      reg(base::EXTI, r) &= ~line;
    }
  };
  set(Exti::IMR, false);
  set(Exti::RTSR, (edges & kRising) != 0);
  set(Exti::FTSR, (edges & kFalling) != 0);
  reg(base::EXTI, Exti::PR) = line;
  set(Exti::IMR, g_input_edges[channel] != 0);
}

bool service() {
  bool spin = false;
  // Edges that came due together (QEMU was descheduled) are produced in the order they were
  // requested, so the achieved stamps keep that order.
  uint8_t order[kOutputs] = {0, 1};
  static_assert(kOutputs == 2, "ordering written for two outputs");
  auto next_edge = [](const Output& o) { return o.phase == Phase::before_active_edge ? o.at : o.fired_at + o.width; };
  if (g_outputs[1].phase != Phase::idle &&
      (g_outputs[0].phase == Phase::idle ||
       static_cast<int32_t>(next_edge(g_outputs[1]) - next_edge(g_outputs[0])) < 0)) {
    order[0] = 1;
    order[1] = 0;
  }
  for (const uint8_t ch : order) {
    Output& o = g_outputs[ch];
    const uint32_t now = rig_timer_now();
    if (o.phase == Phase::before_active_edge && reached(now, o.at)) {
      o.fired_at = now;
      o.phase = Phase::before_inactive_edge;
    } else if (o.phase == Phase::before_inactive_edge && reached(now, o.fired_at + o.width)) {
      o.phase = Phase::idle;
      if (g_sinks.pulse_fired != nullptr) g_sinks.pulse_fired(g_sinks.context, ch, o.fired_at, now - o.fired_at);
    }
    // Spin only when the next edge is near; farther ones are reached from sleep by the next
    // housekeeping tick. A vCPU that spins all the time is what a loaded host deschedules first.
    if (o.phase != Phase::idle && static_cast<int32_t>(next_edge(o) - now) < static_cast<int32_t>(kSpinWindowTicks)) {
      spin = true;
    }
  }
  return spin;
}

}  // namespace timerig::stm32f4::timing_io

extern "C" void EXTI0_IRQHandler() { timerig::stm32f4::timing_io::on_exti(0); }
extern "C" void EXTI1_IRQHandler() { timerig::stm32f4::timing_io::on_exti(1); }
