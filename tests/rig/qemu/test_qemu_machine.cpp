// The QEMU launcher itself: it refuses what it cannot run with a clear error and never leaves a
// QEMU process behind, whichever way the run ends.

#include <catch2/catch.hpp>

#include <signal.h>

#include <cerrno>
#include <stdexcept>

#include "core/errors.hpp"
#include "rig/qemu/qemu_machine.hpp"

using namespace timerig;
using timerig::rig::host::QemuMachine;
using timerig::rig::host::QemuOptions;

namespace {
bool process_exists(pid_t pid) { return ::kill(pid, 0) == 0 || errno != ESRCH; }
}  // namespace

TEST_CASE("qemu machine: a missing firmware image is bad input, a missing QEMU a device error") {
  MonotonicHostClock clock;
  QemuOptions o;
  o.firmware = "/nonexistent/firmware.elf";
  CHECK_THROWS_AS(QemuMachine(o, clock), BadInput);
  o.firmware = TIMERIG_QEMU_FIRMWARE;
  o.qemu = "qemu-system-arm-that-does-not-exist";
  CHECK_THROWS_AS(QemuMachine(o, clock), DeviceError);
}

TEST_CASE("qemu machine: QEMU is stopped when the run ends, also when it ends in an exception") {
  MonotonicHostClock clock;
  QemuOptions o;
  o.firmware = TIMERIG_QEMU_FIRMWARE;
  pid_t pid = -1;
  {
    QemuMachine m(o, clock);
    pid = m.pid();
    REQUIRE(m.running());
    m.stop();
    CHECK_FALSE(m.running());
  }
  CHECK_FALSE(process_exists(pid));
  try {
    QemuMachine m(o, clock);
    pid = m.pid();
    REQUIRE(process_exists(pid));
    throw std::runtime_error("a procedure failed");
  } catch (const std::runtime_error&) {
  }
  CHECK_FALSE(process_exists(pid));
}
