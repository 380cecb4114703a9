// The USART link's transmit path: bytes queue in a ring that the TXE interrupt drains. A write
// longer than the ring must wait for room while the interrupt sends, and finish.

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "tests/board/register_addresses.hpp"
#include "tests/board/simulated_stm32.hpp"
#include "usart_link.hpp"

using namespace timerig::test::board;
namespace usart_link = timerig::stm32f4::usart_link;

namespace {
using timerig::test::board::address::kUsart1Brr;

/// Runs `work` on its own thread and gives up on it after `limit`: a board-code wait that nothing
/// can end spins on RAM, where no simulated register access could notice it.
template <class Work>
bool finishes_within(std::chrono::seconds limit, Work work) {
  std::atomic<bool> done{false};
  std::thread t([&] {
    work();
    done = true;
  });
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!done) {
    std::fprintf(stderr, "the write never returned: it waits for room that nothing frees (deadlock)\n");
    std::fflush(stderr);
    std::_Exit(1);  // the stuck thread cannot be joined
  }
  t.join();
  return true;
}
}  // namespace

TEST_CASE("board USART: a write longer than the transmit buffer finishes, every byte on the wire in order") {
  SimulatedStm32 sim;
  usart_link::init(460'800, 84'000'000);
  CHECK(sim.peek(kUsart1Brr) == 182);  // 84 MHz / 460800 = 182.3: 0.16 % fast
  std::vector<std::uint8_t> data(3000);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 7 + 1);
  REQUIRE(finishes_within(std::chrono::seconds(30), [&] {
    usart_link::write(data.data(), 1000);
    usart_link::write(data.data() + 1000, 2000);  // more than the 1024-byte ring at once
  }));
  sim.advance(data.size() * sim.usart_byte_ticks + 1000);
  CHECK(sim.transmitted() == data);
  CHECK_FALSE(usart_link::service());  // nothing left queued
  CHECK(sim.violations().empty());
}
