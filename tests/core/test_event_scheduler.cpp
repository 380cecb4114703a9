#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "core/sim/event_scheduler.hpp"
#include "core/sim/sim_world.hpp"

using namespace timerig;
using timerig::sim::EventScheduler;

TEST_CASE("events run in time order, ties in the order they were scheduled") {
  EventScheduler s;
  std::vector<std::string> order;
  s.schedule_at(SimTime::from_ns(300), [&] { order.push_back("c"); });
  s.schedule_at(SimTime::from_ns(100), [&] { order.push_back("a"); });
  s.schedule_at(SimTime::from_ns(200), [&] { order.push_back("b1"); });
  s.schedule_at(SimTime::from_ns(200), [&] { order.push_back("b2"); });
  s.run_until(SimTime::from_ns(1000));
  CHECK(order == std::vector<std::string>{"a", "b1", "b2", "c"});
  CHECK(s.now() == SimTime::from_ns(1000));
}

TEST_CASE("the clock stands at each event's time while it runs, and never goes back") {
  EventScheduler s;
  std::vector<std::int64_t> seen;
  s.schedule_after(milliseconds(5), [&] {
    seen.push_back(s.now().ns());
    // Scheduling into the past runs at the current instant, not before it.
    s.schedule_at(SimTime::from_ns(1), [&] { seen.push_back(s.now().ns()); });
  });
  s.run_for(seconds(1));
  REQUIRE(seen.size() == 2);
  CHECK(seen[0] == 5'000'000);
  CHECK(seen[1] == 5'000'000);
}

TEST_CASE("run_until stops at its horizon and leaves later events pending") {
  EventScheduler s;
  int ran = 0;
  s.schedule_at(SimTime::from_ns(10), [&] { ++ran; });
  s.schedule_at(SimTime::from_ns(20), [&] { ++ran; });
  s.run_until(SimTime::from_ns(15));
  CHECK(ran == 1);
  CHECK(s.pending() == 1);
  CHECK(s.now() == SimTime::from_ns(15));
  s.run_until(SimTime::from_ns(20));
  CHECK(ran == 2);
}

TEST_CASE("a cancelled event does not run; cancelling twice or after running says so") {
  EventScheduler s;
  int ran = 0;
  const auto a = s.schedule_after(seconds(1), [&] { ++ran; });
  const auto b = s.schedule_after(seconds(2), [&] { ++ran; });
  CHECK(s.cancel(a));
  CHECK_FALSE(s.cancel(a));
  s.run_for(seconds(3));
  CHECK(ran == 1);
  CHECK_FALSE(s.cancel(b));
  CHECK(s.pending() == 0);
}

TEST_CASE("a periodic process over ten simulated minutes runs exactly its events") {
  EventScheduler s;
  int ticks = 0;
  std::function<void()> tick = [&] {
    ++ticks;
    s.schedule_after(milliseconds(10), tick);
  };
  s.schedule_at(SimTime{}, tick);
  s.run_until(SimTime{} + seconds(600));
  CHECK(ticks == 60001);  // t = 0, 10 ms, ..., 600 s inclusive
}

TEST_CASE("random streams are deterministic per seed and independent per component") {
  sim::SimWorld w1(42);
  sim::SimWorld w2(42);
  sim::SimWorld w3(43);
  auto a1 = w1.rng("camera");
  auto a2 = w2.rng("camera");
  auto b1 = w1.rng("rig");
  auto c1 = w3.rng("camera");
  const auto x = a1.next_u64();
  CHECK(x == a2.next_u64());
  CHECK(x != b1.next_u64());
  CHECK(x != c1.next_u64());
}
