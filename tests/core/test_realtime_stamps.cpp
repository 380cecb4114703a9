// CLOCK_REALTIME stamps onto the canonical clock, each with the offset read around its own call:
// a step of the system clock (NTP step, leap second) must move no stamp.

#include <catch2/catch.hpp>

#include "core/time/realtime_stamps.hpp"

using namespace timerig;

namespace {
constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kEpoch = 1'700'000'000 * kS;  // CLOCK_REALTIME - host time before the step

timespec realtime_of(std::int64_t host_ns, std::int64_t offset_ns) {
  const std::int64_t r = host_ns + offset_ns;
  return {static_cast<time_t>(r / kS), static_cast<long>(r % kS)};
}
RealtimeReading at(std::int64_t host_ns, std::int64_t offset_ns) {
  return {HostTime::from_ns(host_ns), Duration{offset_ns}};
}
}  // namespace

TEST_CASE("realtime stamps: a clock step during the call places each stamp on its side of the step") {
  // The call runs from host 100 s to 100.2 s; the realtime clock is stepped at 100.1 s, by more than
  // the call lasted (a smaller step inside one call cannot be told from the slew of a busy NTP).
  for (const std::int64_t step : {+kS, -kS, -kS / 2, +3 * kS}) {
    CAPTURE(step);
    const auto before = at(100 * kS, kEpoch);
    const auto after = at(100 * kS + 200'000'000, kEpoch + step);
    const std::int64_t early = 100 * kS + 50'000'000;  // stamped before the step
    const std::int64_t late = 100 * kS + 150'000'000;  // stamped after it
    CHECK(host_time_from_realtime(realtime_of(early, kEpoch), before, after).ns() == early);
    CHECK(host_time_from_realtime(realtime_of(late, kEpoch + step), before, after).ns() == late);
    // Stamped before the call began (held in a queue): the offset of before the step. (Not within
    // a step's size of the call: a stamp the step repeats, as a leap second repeats a second of
    // CLOCK_REALTIME, cannot be placed by its value alone.)
    const std::int64_t queued = 98 * kS + kS / 2;
    CHECK(host_time_from_realtime(realtime_of(queued, kEpoch), before, after).ns() == queued);
  }
}

TEST_CASE("realtime stamps: without a step the stamp takes the offset read after its call") {
  // A slewing clock: the offset moved by 20 µs over the call; the later reading is the nearer one.
  const auto before = at(10 * kS, kEpoch);
  const auto after = at(10 * kS + 1'000'000, kEpoch + 20'000);
  const std::int64_t t = 10 * kS + 999'000;
  CHECK(host_time_from_realtime(realtime_of(t, kEpoch + 20'000), before, after).ns() == t);
  CHECK(host_time_from_realtime(realtime_of(t, kEpoch), at(0, kEpoch), at(0, kEpoch)).ns() == t);
}

TEST_CASE("realtime stamps: the system reading brackets CLOCK_REALTIME with the host clock") {
  MonotonicHostClock host;
  SystemRealtimeClock realtime(host);
  const HostTime h0 = host.now();
  const RealtimeReading r = realtime.read();
  const HostTime h1 = host.now();
  CHECK(h0 <= r.host);
  CHECK(r.host <= h1);
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  const HostTime converted = host_time_from_realtime(now, r, r);
  // The conversion of "now" lands on the host clock's now, within the reading's own bracket.
  CHECK(std::abs((converted - host.now()).count()) < 1'000'000);
}
