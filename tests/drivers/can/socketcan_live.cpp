// Live test of the SocketCAN backend on a virtual CAN interface (vcan0): a frame sent comes back as
// our own echo with a kernel stamp. Exits 77 (skipped) when the kernel has no CAN or no vcan0.

#include <cstdio>

#include "core/errors.hpp"
#include "core/time/clock.hpp"
#include "drivers/can/socketcan/socketcan_bus.hpp"

using namespace timerig;

int main() {
  std::string why;
  if (!can::socketcan_available(&why)) {
    std::printf("skipped: this kernel has no SocketCAN: %s\n", why.c_str());
    return 77;
  }
  MonotonicHostClock clock;
  try {
    can::SocketCanBus bus(can::SocketCanOptions{.interface = "vcan0"}, clock);
    can::CanFrame f;
    f.id = 0x123456;
    f.len = 3;
    f.data = {1, 2, 3};
    const HostTime sent = clock.now();
    bus.send(f);
    bus.pump(milliseconds(100));
    const auto echo = bus.receive();
    if (!echo || !echo->echo || echo->id != f.id || echo->received < sent) {
      std::printf("FAIL: no echo of the sent frame with a later kernel stamp\n");
      return 1;
    }
    std::printf("ok: echo after %.1f us\n", to_microseconds(echo->received - sent));
    return 0;
  } catch (const DeviceError& e) {
    std::printf("skipped: no virtual CAN interface: %s\n", e.what());
    return 77;
  }
}
