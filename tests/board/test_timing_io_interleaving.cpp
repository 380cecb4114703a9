// The main loop's register updates against the TIM2 interrupt, every interleaving. arm_pulse,
// disarm_pulse and configure_capture read-modify-write DIER, CCER and CCMR1/2 while the compare
// interrupt rewrites the same registers; the LED (CH3) and trigger (CH4) share CCMR2. Here one
// output's pulse is in flight and its edge (or an input edge) happens before each register access
// of the main loop's operation in turn, with the interrupt taken there. Whatever the interleaving,
// every pulse must drive its pin exactly as requested and be reported once, and a full counter wrap
// later nothing may fire again.

#include <catch2/catch.hpp>

#include <string>

#include "tests/board/board_fixture.hpp"

using namespace timerig::test::board;
namespace timing_io = timerig::stm32f4::timing_io;

namespace {

enum class Op { arm_other, disarm_other, configure_input0, configure_input1 };
enum class Event { active_edge, inactive_edge, input_edge };

constexpr std::uint32_t kAt = 1000;
constexpr std::uint32_t kWidth = 500;
constexpr std::uint32_t kOtherAt = 3000;
constexpr std::uint32_t kOtherWidth = 200;
constexpr std::uint32_t kEdgeAt = 2500;
constexpr std::uint8_t kRising = 1;
constexpr std::uint8_t kBoth = 3;

const char* name(Op op) {
  switch (op) {
    case Op::arm_other:
      return "arm_pulse(other)";
    case Op::disarm_other:
      return "disarm_pulse(other)";
    case Op::configure_input0:
      return "configure_capture(0, both)";
    case Op::configure_input1:
      return "configure_capture(1, rising)";
  }
  return "?";
}

const char* name(Event e) {
  switch (e) {
    case Event::active_edge:
      return "its active edge";
    case Event::inactive_edge:
      return "its inactive edge";
    case Event::input_edge:
      return "a rising edge on input 0 (at 2500)";
  }
  return "?";
}

struct Outcome {
  std::size_t accesses = 0;  ///< register accesses the operation made
  std::string failure;       ///< empty when everything held
};

/// Output `busy` has a pulse in flight; `op` runs on the main loop; `event` happens before the
/// operation's access number `inject_at` (or after the operation when it made fewer accesses).
Outcome run_case(std::uint8_t busy, Op op, Event event, std::size_t inject_at) {
  BoardFixture f;
  const std::uint8_t other = 1 - busy;
  const bool input0_rising = event == Event::input_edge;
  if (input0_rising) timing_io::configure_capture(0, kRising);
  REQUIRE(timing_io::arm_pulse(busy, kAt, kWidth, false));
  if (op == Op::disarm_other) REQUIRE(timing_io::arm_pulse(other, kOtherAt, kOtherWidth, false));
  // Up to one tick before the event.
  const std::uint32_t event_at = event == Event::inactive_edge ? kAt + kWidth
                                 : event == Event::input_edge  ? kEdgeAt
                                                               : kAt;
  f.sim.advance_to_counter(event_at - 1);
  bool injected = false;
  const auto inject = [&] {
    injected = true;
    if (event == Event::input_edge) {
      f.sim.advance(1);
      f.sim.drive_input(kInputPin[0], true);
    } else {
      f.sim.advance(1);  // the compare match, and its interrupt taken right here
    }
  };
  f.sim.reset_access_count();
  f.sim.before_main_access = [&](std::size_t index) {
    if (index == inject_at) inject();
  };
  switch (op) {
    case Op::arm_other:
      timing_io::arm_pulse(other, kOtherAt, kOtherWidth, false);
      break;
    case Op::disarm_other:
      timing_io::disarm_pulse(other);
      break;
    case Op::configure_input0:
      timing_io::configure_capture(0, kBoth);
      break;
    case Op::configure_input1:
      timing_io::configure_capture(1, kRising);
      break;
  }
  f.sim.before_main_access = nullptr;
  Outcome out;
  out.accesses = f.sim.main_accesses();
  if (!injected) inject();
  f.sim.advance_to_counter(10'000);
  const std::size_t reports_before_wrap = f.fired.size();
  const std::size_t busy_edges_before_wrap = driven_edges(f.sim, kOutputPin[busy]).size();
  const std::size_t other_edges_before_wrap = driven_edges(f.sim, kOutputPin[other]).size();
  f.sim.advance(kWrap);  // a stale compare or interrupt enable would fire again on the way round

  auto fail = [&](const std::string& what) {
    if (out.failure.empty()) out.failure = what;
  };
  const auto busy_edges = driven_edges(f.sim, kOutputPin[busy]);
  if (busy_edges.size() != 2 || !busy_edges[0].high || busy_edges[0].at != kAt || busy_edges[1].high ||
      busy_edges[1].at != kAt + kWidth) {
    std::string edges;
    for (const auto& e : busy_edges) edges += (e.high ? " up@" : " down@") + std::to_string(e.at);
    fail("output " + std::to_string(busy) + " pin edges:" + edges + " (want up@1000 down@1500)");
  }
  const auto busy_reports = f.fired_on(busy);
  if (busy_reports.size() != 1 || busy_reports[0].at != kAt || busy_reports[0].width != kWidth) {
    fail("output " + std::to_string(busy) + " reported " + std::to_string(busy_reports.size()) +
         " times (want once, at 1000 width 500)");
  }
  const auto other_edges = driven_edges(f.sim, kOutputPin[other]);
  const auto other_reports = f.fired_on(other);
  if (op == Op::arm_other) {
    if (other_edges.size() != 2 || other_edges[0].at != kOtherAt || other_edges[1].at != kOtherAt + kOtherWidth ||
        other_reports.size() != 1 || other_reports[0].at != kOtherAt || other_reports[0].width != kOtherWidth) {
      fail("output " + std::to_string(other) + " made " + std::to_string(other_edges.size()) + " pin edges and " +
           std::to_string(other_reports.size()) + " reports (want up@3000 down@3200, reported once)");
    }
  } else if (!other_edges.empty() || !other_reports.empty()) {
    fail("output " + std::to_string(other) + " fired although it was disarmed or never armed");
  }
  if (f.fired.size() != reports_before_wrap || busy_edges.size() != busy_edges_before_wrap ||
      other_edges.size() != other_edges_before_wrap) {
    fail("something fired again a counter wrap later");
  }
  if (event == Event::input_edge) {
    if (f.captured.size() != 1 || f.captured[0].channel != 0 || f.captured[0].counter != kEdgeAt ||
        (op != Op::configure_input0 && f.captured[0].edge != kRising)) {
      fail("input 0 captured " + std::to_string(f.captured.size()) + " edges (want one, at 2500)");
    }
  }
  for (const auto& v : f.sim.violations()) fail("reference-manual violation: " + v);
  return out;
}

}  // namespace

TEST_CASE("board TIM2: an interrupt between any two register accesses of arm/disarm/configure loses no edge") {
  int cases = 0;
  for (const std::uint8_t busy : {std::uint8_t{0}, std::uint8_t{1}}) {
    for (const Op op : {Op::arm_other, Op::disarm_other, Op::configure_input0, Op::configure_input1}) {
      for (const Event event : {Event::active_edge, Event::inactive_edge, Event::input_edge}) {
        if (event == Event::input_edge && (op == Op::configure_input0 || op == Op::configure_input1)) {
          continue;  // reconfiguring the input that is capturing is its own question
        }
        // Every access of the operation, and once after it.
        const std::size_t accesses = run_case(busy, op, event, ~std::size_t{0}).accesses;
        REQUIRE(accesses > 3);
        for (std::size_t k = 0; k <= accesses; ++k) {
          const Outcome o = run_case(busy, op, event, k);
          ++cases;
          INFO("output " << int{busy} << " busy, main loop runs " << name(op) << ", " << name(event)
                         << " before its register access " << k << " of " << accesses);
          REQUIRE(o.failure == "");
        }
      }
    }
  }
  INFO(cases << " interleavings");
  CHECK(cases >= 200);
}
