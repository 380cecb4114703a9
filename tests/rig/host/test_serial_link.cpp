// The termios serial link against a pseudo-terminal: raw configuration, bytes both ways, arrival
// stamps corrected for the bytes' time on the wire, and loss when the other end goes away.

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <vector>

#include "rig/host/serial_link.hpp"

using namespace timerig;
using timerig::rig::host::SerialLink;

namespace {
/// A clock that stands still: stamps are then exactly the wire-time corrections.
class FixedClock final : public HostClock {
 public:
  [[nodiscard]] HostTime now() const override { return HostTime::from_ns(1'000'000'000); }
};

struct Pty {
  int master = -1;
  int slave = -1;
  std::string slave_name;
  Pty() {
    char name[256];
    REQUIRE(::openpty(&master, &slave, name, nullptr, nullptr) == 0);
    slave_name = name;
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
};
}  // namespace

TEST_CASE("serial link: pieces end at frame delimiters, each stamped when its delimiter arrived") {
  Pty pty;
  FixedClock clock;
  SerialLink link(pty.slave_name, 115'200, clock);
  CHECK(link.byte_time() == nanoseconds(86'805));  // 10 bits at 115200 baud
  struct Piece {
    HostTime at;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Piece> pieces;
  link.on_receive([&](HostTime at, std::span<const std::uint8_t> b) { pieces.push_back({at, {b.begin(), b.end()}}); });
  const std::uint8_t wire[] = {1, 2, 0, 3, 4, 5, 0, 6};
  REQUIRE(::write(pty.master, wire, sizeof wire) == static_cast<ssize_t>(sizeof wire));
  for (int i = 0; i < 50 && pieces.size() < 3; ++i) link.poll(milliseconds(20));
  REQUIRE(pieces.size() == 3);
  CHECK(pieces[0].bytes == std::vector<std::uint8_t>{1, 2, 0});
  CHECK(pieces[1].bytes == std::vector<std::uint8_t>{3, 4, 5, 0});
  CHECK(pieces[2].bytes == std::vector<std::uint8_t>{6});
  // Read at once at t: the first delimiter had 5 bytes behind it, the second 1.
  CHECK(pieces[2].at == clock.now());
  CHECK(pieces[1].at == clock.now() - link.byte_time() * 1);
  CHECK(pieces[0].at == clock.now() - link.byte_time() * 5);

  const std::uint8_t out[] = {9, 8, 0};
  link.write(out);
  std::uint8_t back[3] = {};
  for (int i = 0; i < 50; ++i) {
    if (::read(pty.master, back, sizeof back) == 3) break;
    ::usleep(2000);
  }
  CHECK(back[0] == 9);
  CHECK(back[2] == 0);
}

TEST_CASE("serial link: an unknown baud rate is bad input, a missing device a device error") {
  FixedClock clock;
  Pty pty;
  CHECK_THROWS_AS(SerialLink(pty.slave_name, 12345, clock), BadInput);
  CHECK_THROWS_AS(SerialLink("/dev/nonexistent-serial", 115200, clock), DeviceError);
}

TEST_CASE("serial link: a pseudo-terminal refuses TIOCSSERIAL, and that is recorded, not an error") {
  Pty pty;
  FixedClock clock;
  SerialLink link(pty.slave_name, 460'800, clock);
  const auto& s = link.latency_settings();
  CHECK_FALSE(s.low_latency);
  CHECK_THAT(s.low_latency_error, Catch::Contains("TIOCGSERIAL"));
  // Not a USB bridge: no latency timer to lower, nothing to warn about.
  CHECK(s.usb_device.empty());
  CHECK_FALSE(s.latency_timer_ms.has_value());
  CHECK(s.warning.empty());
  const auto p = link.provenance();
  CHECK(p["link"] == "serial:" + pty.slave_name);
  CHECK(p["low_latency"] == false);
  CHECK(p["latency_timer_ms"].is_null());
  CHECK_FALSE(p.contains("warning"));
}
