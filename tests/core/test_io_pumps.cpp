// The real runtime's pumps: a device's pump runs while its registration lives and never after,
// even when devices open and close from inside a pump; an idle runtime sleeps rather than spins.

#include <catch2/catch.hpp>

#include <optional>
#include <vector>

#include "core/runtime/io_pumps.hpp"
#include "core/runtime/runtime.hpp"

using namespace timerig;

TEST_CASE("a pump runs while its registration lives and shares the slice with the others") {
  IoPumps pumps;
  CHECK_FALSE(pumps.run(milliseconds(4)));
  std::vector<Duration> a;
  std::vector<Duration> b;
  auto ra = pumps.add([&](Duration d) { a.push_back(d); });
  {
    auto rb = pumps.add([&](Duration d) { b.push_back(d); });
    CHECK(pumps.run(milliseconds(4)));
    CHECK(pumps.size() == 2);
  }
  CHECK(pumps.size() == 1);
  CHECK(pumps.run(milliseconds(4)));
  REQUIRE(a.size() == 2);
  REQUIRE(b.size() == 1);
  CHECK(a[0] == milliseconds(2));
  CHECK(b[0] == milliseconds(2));
  CHECK(a[1] == milliseconds(4));

  // Moving a registration moves the ownership, not the pump.
  auto moved = std::move(ra);
  CHECK_FALSE(ra.active());  // NOLINT(bugprone-use-after-move): a moved-from registration is empty
  CHECK(moved.active());
  CHECK(pumps.size() == 1);
  moved.reset();
  CHECK(pumps.size() == 0);
  CHECK_FALSE(pumps.run(milliseconds(4)));
  CHECK(a.size() == 2);
}

TEST_CASE("a pump may close another device or itself, and open a new one, while the pumps run") {
  IoPumps pumps;
  int first = 0;
  int second = 0;
  int opened = 0;
  std::optional<IoPumps::Registration> r1;
  std::optional<IoPumps::Registration> r2;
  std::optional<IoPumps::Registration> r3;
  r1 = pumps.add([&](Duration) {
    ++first;
    r2.reset();  // closes the next device before its turn this round: it must not run
    r1.reset();  // and closes itself: this pump object stays alive until it returns
    r3 = pumps.add([&](Duration) { ++opened; });
  });
  r2 = pumps.add([&](Duration) { ++second; });
  CHECK(pumps.run(milliseconds(2)));
  CHECK(first == 1);
  CHECK(second == 0);
  CHECK(opened == 0);  // opened this round: its first turn is the next one
  CHECK(pumps.run(milliseconds(2)));
  CHECK(first == 1);
  CHECK(opened == 1);
  CHECK(pumps.size() == 1);
}

TEST_CASE("a registration may outlive the pumps it came from") {
  std::optional<IoPumps::Registration> kept;
  {
    IoPumps pumps;
    kept = pumps.add([](Duration) {});
    CHECK(kept->active());
  }
  CHECK_FALSE(kept->active());
  kept.reset();  // no table to remove from: nothing happens
}

TEST_CASE("the real runtime passes time through its live pumps only") {
  RealRuntime runtime;
  int polled = 0;
  {
    const auto registration = runtime.add_pump([&](Duration max_wait) {
      ++polled;
      CHECK(max_wait <= milliseconds(5));
    });
    runtime.wait_for(milliseconds(2));
  }
  CHECK(polled > 0);
  const int before = polled;
  runtime.wait_for(milliseconds(2));
  CHECK(polled == before);
}
