#pragma once
// The board's timing code (timing_io_board.cpp, rig_timer.cpp) on a simulated STM32F405, started as
// main() starts it, with every report it makes to its sinks recorded. Output channel 0 (LED) is PA2
// = TIM2_CH3, channel 1 (trigger) PA3 = TIM2_CH4; input 0 (PPS) is PA0 = CH1, input 1 PA1 = CH2.

#include <cstdint>
#include <map>
#include <vector>

#include "rig_timer.hpp"
#include "tests/board/simulated_stm32.hpp"
#include "timing_io.hpp"

namespace timerig::test::board {

inline constexpr unsigned kOutputPin[2] = {2, 3};
inline constexpr unsigned kInputPin[2] = {0, 1};
inline constexpr unsigned kIrqTim2 = 28;
inline constexpr std::uint64_t kWrap = 1ULL << 32U;

struct FiredReport {
  std::uint8_t channel;
  std::uint32_t at;
  std::uint32_t width;
  std::uint64_t reported_at;  ///< sim time of the report
};

struct CapturedReport {
  std::uint8_t channel;
  std::uint8_t edge;  ///< 1 rising, 2 falling
  std::uint32_t counter;
};

class BoardFixture {
 public:
  explicit BoardFixture(Part part = Part::f405) : sim(part) {
    stm32f4::rig_timer_init(84'000'000);
    stm32f4::timing_io::Sinks sinks;
    sinks.context = this;
    sinks.pulse_fired = [](void* self, std::uint8_t channel, std::uint32_t at, std::uint32_t width) {
      auto* f = static_cast<BoardFixture*>(self);
      f->fired.push_back(FiredReport{channel, at, width, f->sim.now()});
    };
    sinks.captured = [](void* self, std::uint8_t channel, std::uint8_t edge, std::uint32_t counter) {
      static_cast<BoardFixture*>(self)->captured.push_back(CapturedReport{channel, edge, counter});
    };
    sinks.capture_lost = [](void* self, std::uint8_t channel, std::uint32_t count) {
      static_cast<BoardFixture*>(self)->lost[channel] += count;
    };
    stm32f4::timing_io::init(sinks);
  }

  /// The fired reports of one output channel.
  [[nodiscard]] std::vector<FiredReport> fired_on(std::uint8_t channel) const {
    std::vector<FiredReport> out;
    for (const auto& f : fired) {
      if (f.channel == channel) out.push_back(f);
    }
    return out;
  }

  SimulatedStm32 sim;
  std::vector<FiredReport> fired;
  std::vector<CapturedReport> captured;
  std::map<std::uint8_t, std::uint32_t> lost;
};

/// The edges an output pin made: each change to a driven level after `from` (sim time).
struct PinEdge {
  std::uint64_t at;
  bool high;
};
inline std::vector<PinEdge> driven_edges(const SimulatedStm32& sim, unsigned pin) {
  std::vector<PinEdge> out;
  PinLevel previous = PinLevel::floating;
  for (const auto& c : sim.pin_history(pin)) {
    if (c.level != PinLevel::floating && previous != PinLevel::floating) {
      out.push_back(PinEdge{c.at, c.level == PinLevel::high});
    }
    previous = c.level;
  }
  return out;
}

}  // namespace timerig::test::board
