#include <catch2/catch.hpp>

#include "core/sim/sim_line.hpp"

using namespace timerig;
using timerig::sim::SimLine;

TEST_CASE("a line integrates its level over a window, with partial overlap") {
  SimLine led;
  led.set(SimTime::from_ns(1000), 1.0);
  led.set(SimTime::from_ns(3000), 0.0);
  CHECK(led.integral(SimTime::from_ns(0), SimTime::from_ns(10000)) == Approx(2000e-9));
  CHECK(led.integral(SimTime::from_ns(2000), SimTime::from_ns(10000)) == Approx(1000e-9));
  CHECK(led.integral(SimTime::from_ns(1500), SimTime::from_ns(2500)) == Approx(1000e-9));
  CHECK(led.integral(SimTime::from_ns(3000), SimTime::from_ns(4000)) == 0.0);
  CHECK(led.level_at(SimTime::from_ns(2999)) == 1.0);
  CHECK(led.level_at(SimTime::from_ns(3000)) == 0.0);
}

TEST_CASE("listeners see every change; forgetting history keeps the level in force") {
  SimLine line;
  int edges = 0;
  line.subscribe([&](SimTime, double) { ++edges; });
  line.set(SimTime::from_ns(10), 1.0);
  line.set(SimTime::from_ns(11), 1.0);  // no change: no edge
  line.set(SimTime::from_ns(20), 0.0);
  line.set(SimTime::from_ns(30), 1.0);
  CHECK(edges == 3);
  line.forget_before(SimTime::from_ns(25));
  CHECK(line.level_at(SimTime::from_ns(26)) == 0.0);
  CHECK(line.level_at(SimTime::from_ns(31)) == 1.0);
  CHECK(line.transitions(SimTime::from_ns(0), SimTime::from_ns(100)).size() == 2);
  CHECK_THROWS(line.set(SimTime::from_ns(5), 0.0));
}
