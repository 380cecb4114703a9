// The simulated CAN bus: frames hold the bus for their wire time, and when several parties have
// frames waiting, arbitration sends the lowest identifier first, whoever queued it first.

#include <catch2/catch.hpp>

#include "drivers/can/mock/mock_can_bus.hpp"

using namespace timerig;
using namespace timerig::can;

namespace {
CanFrame frame(std::uint32_t id, bool extended, std::uint8_t len = 8) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.len = len;
  return f;
}
}  // namespace

TEST_CASE("mock CAN bus: a busy bus is won by the lowest identifier, not by the first sender") {
  sim::SimWorld world(1);
  MockCanBus bus(world, 1e6);
  std::vector<std::pair<std::uint32_t, SimTime>> seen;  // what a listening node receives, when
  bus.attach([&](const CanFrame& f) { seen.emplace_back(f.id, world.now()); });
  const int a = bus.attach([](const CanFrame&) {});
  const int b = bus.attach([](const CanFrame&) {});

  // The host starts a frame; while it is on the wire, node a queues a low-priority frame, then
  // node b a high-priority one, then the host a standard frame whose 11 bits tie with b's base id.
  bus.send(frame(0x1F000000, true));
  bus.node_send(a, frame(0x18000001, true));
  bus.node_send(b, frame(0x04000002, true));
  bus.send(frame(0x04000002 >> 18, false));
  world.scheduler().run_for(milliseconds(5));

  REQUIRE(seen.size() == 4);
  // Never pre-empted: the host's first frame ends first; then the standard frame (ties b's base id,
  // dominant IDE), then b, then a.
  CHECK(seen[0].first == 0x1F000000);
  CHECK(seen[1].first == (0x04000002 >> 18));
  CHECK(seen[2].first == 0x04000002);
  CHECK(seen[3].first == 0x18000001);
  // Each frame follows the previous one back to back.
  CHECK(seen[1].second == seen[0].second + bus.wire_time(frame(0x04000002 >> 18, false)));
  CHECK(seen[2].second == seen[1].second + bus.wire_time(frame(0x04000002, true)));
  CHECK(seen[3].second == seen[2].second + bus.wire_time(frame(0x18000001, true)));
  // The host gets its own two frames back as echoes, and a's and b's as received frames.
  int echoes = 0;
  int received = 0;
  while (const auto f = bus.receive()) {
    (f->echo ? echoes : received) += 1;
  }
  CHECK(echoes == 2);
  CHECK(received == 2);
}
