#include <catch2/catch.hpp>

#include "exchange_builder.hpp"
#include "rig/sync/burst_selector.hpp"

using namespace timerig;
using namespace timerig::rig;
using testing::exchange_at;

namespace {
SyncExchange sent(int tick_ms, int delay_us) {
  return exchange_at(HostTime{} + milliseconds(tick_ms), seconds(3), microseconds(delay_us), microseconds(400));
}
}  // namespace

TEST_CASE("a burst's fastest exchange is its pick, once all of it is in") {
  BurstSelector s(4, milliseconds(5));
  CHECK(s.offer(sent(1000, 900)).empty());
  CHECK(s.offer(sent(1005, 450)).empty());
  CHECK(s.offer(sent(1010, 700)).empty());
  const auto done = s.offer(sent(1015, 600));
  REQUIRE(done.size() == 1);
  CHECK(done[0].fastest.t1 == HostTime{} + milliseconds(1005));
  CHECK(done[0].members.size() == 4);
  CHECK_FALSE(s.flush());
}

TEST_CASE("a burst with a lost exchange finishes when the next burst starts, or when flushed") {
  BurstSelector s(4, milliseconds(5));
  s.offer(sent(1000, 800));
  s.offer(sent(1010, 500));  // the one at 1005 was lost
  s.offer(sent(1015, 600));
  const auto done = s.offer(sent(1250, 300));  // the next burst
  REQUIRE(done.size() == 1);
  CHECK(done[0].members.size() == 3);
  CHECK(done[0].fastest.t1 == HostTime{} + milliseconds(1010));
  const auto rest = s.flush();
  REQUIRE(rest);
  CHECK(rest->members.size() == 1);
  CHECK(rest->fastest.t1 == HostTime{} + milliseconds(1250));
}

TEST_CASE("with bursts of one every exchange is picked at once") {
  BurstSelector s(1, milliseconds(5));
  for (int i = 0; i < 3; ++i) {
    const auto done = s.offer(sent(1000 + 2 * i, 500 + 100 * i));
    REQUIRE(done.size() == 1);
    CHECK(done[0].fastest.t1 == HostTime{} + milliseconds(1000 + 2 * i));
  }
}
