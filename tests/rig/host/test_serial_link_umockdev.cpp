// The serial link on an emulated USB-UART bridge. umockdev's testbed holds the bridge's sysfs tree
// (USB device 0403:6001, its interface, the usb-serial port carrying `latency_timer`, the tty) and a
// pseudo-terminal behind /dev/ttyUSB0; an ioctl handler plays the bridge driver's TIOCGSERIAL and
// TIOCSSERIAL (older ftdi_sio kernels set the latency timer to 1 ms with ASYNC_LOW_LATENCY, current
// ones leave it alone). Without the
// handler the pseudo-terminal refuses both, as it does on a real pty. Runs under umockdev-wrapper.

#include <fcntl.h>
#include <linux/capability.h>
#include <linux/serial.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <umockdev.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "rig/host/serial_link.hpp"
#include "tests/support/umockdev_ioctl_thread.hpp"

using namespace timerig;
using timerig::rig::host::SerialLink;

namespace {

constexpr const char* kLatencyTimer = "/sys/devices/pci0000:00/0000:00:14.0/usb1/1-1/1-1:1.0/ttyUSB0/latency_timer";

// An FTDI FT232R as the kernel shows it: USB device, interface, usb-serial port, tty.
constexpr const char* kBridge =
    "P: /devices/pci0000:00/0000:00:14.0/usb1/1-1\n"
    "E: SUBSYSTEM=usb\nE: DEVTYPE=usb_device\nA: idVendor=0403\nA: idProduct=6001\nA: busnum=1\nA: devnum=2\n\n"
    "P: /devices/pci0000:00/0000:00:14.0/usb1/1-1/1-1:1.0\n"
    "E: SUBSYSTEM=usb\nE: DEVTYPE=usb_interface\nE: DRIVER=ftdi_sio\nA: bInterfaceNumber=00\n\n"
    "P: /devices/pci0000:00/0000:00:14.0/usb1/1-1/1-1:1.0/ttyUSB0\n"
    "E: SUBSYSTEM=usb-serial\nE: DRIVER=ftdi_sio\nA: latency_timer=16\nA: port_number=0\n\n"
    "P: /devices/pci0000:00/0000:00:14.0/usb1/1-1/1-1:1.0/ttyUSB0/tty/ttyUSB0\n"
    "N: ttyUSB0\nE: SUBSYSTEM=tty\nE: DEVNAME=/dev/ttyUSB0\nE: MAJOR=188\nE: MINOR=0\nA: dev=188:0\n";

class FixedClock final : public HostClock {
 public:
  [[nodiscard]] HostTime now() const override { return HostTime::from_ns(5'000'000'000); }
};

struct Testbed {
  UMockdevTestbed* bed = umockdev_testbed_new();
  Testbed() {
    GError* error = nullptr;
    REQUIRE(umockdev_testbed_add_from_string(bed, kBridge, &error));
  }
  ~Testbed() { g_object_unref(bed); }
  Testbed(const Testbed&) = delete;
  Testbed& operator=(const Testbed&) = delete;
  /// The far end of the pseudo-terminal: the bridge's side of the wire.
  [[nodiscard]] int wire() const { return umockdev_testbed_get_dev_fd(bed, "/dev/ttyUSB0"); }
  [[nodiscard]] std::string real_path(const char* sys_path) const {
    return std::string(umockdev_testbed_get_root_dir(bed)) + sys_path;
  }
};

std::optional<int> latency_timer() {
  std::ifstream in(kLatencyTimer);
  int v = 0;
  if (!(in >> v)) {
    return std::nullopt;
  }
  return v;
}

/// The bridge driver's serial ioctls: flags kept, and (like older ftdi_sio kernels) a latency timer
/// that follows ASYNC_LOW_LATENCY when `ties_timer`.
struct BridgeDriver {
  bool ties_timer = true;
  std::atomic<int> flags{0};
  std::atomic<int> sets{0};

  static gboolean on_ioctl(UMockdevIoctlBase* /*self*/, UMockdevIoctlClient* client, gpointer self) {
    auto* d = static_cast<BridgeDriver*>(self);
    const unsigned long request = umockdev_ioctl_client_get_request(client);
    if (request != TIOCGSERIAL && request != TIOCSSERIAL) {
      return FALSE;
    }
    UMockdevIoctlData* arg =
        umockdev_ioctl_data_resolve(umockdev_ioctl_client_get_arg(client), 0, sizeof(serial_struct), nullptr);
    serial_struct s{};
    if (request == TIOCGSERIAL) {
      s.type = PORT_16550A;
      s.flags = d->flags;
      umockdev_ioctl_data_update(arg, 0, reinterpret_cast<guint8*>(&s), sizeof s);
    } else {
      std::memcpy(&s, arg->data, sizeof s);
      d->flags = s.flags;
      ++d->sets;
      if (d->ties_timer && (s.flags & ASYNC_LOW_LATENCY) != 0) {
        std::ofstream(kLatencyTimer) << "1\n";
      }
    }
    umockdev_ioctl_data_unref(arg);
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }
};

/// Root may write any file; a bench user may not write a root-owned 0444 attribute. Drops the
/// capability that lets root do it, for this thread, while it lives.
class WithoutDacOverride {
 public:
  WithoutDacOverride() {
    REQUIRE(::syscall(SYS_capget, &header_, data_) == 0);
    saved_ = data_[0].effective;
    data_[0].effective &= ~(1U << CAP_DAC_OVERRIDE);
    REQUIRE(::syscall(SYS_capset, &header_, data_) == 0);
  }
  ~WithoutDacOverride() {
    data_[0].effective = saved_;
    ::syscall(SYS_capset, &header_, data_);
  }
  WithoutDacOverride(const WithoutDacOverride&) = delete;
  WithoutDacOverride& operator=(const WithoutDacOverride&) = delete;

 private:
  __user_cap_header_struct header_{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data_[2]{};
  std::uint32_t saved_ = 0;
};

/// Collects what is logged while it lives.
class LogCapture {
 public:
  LogCapture()
      : previous_(spdlog::default_logger()),
        logger_(std::make_shared<spdlog::logger>("capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(text_))) {
    spdlog::set_default_logger(logger_);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  [[nodiscard]] std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::shared_ptr<spdlog::logger> previous_;
  std::shared_ptr<spdlog::logger> logger_;
};

void check_bytes_flow(SerialLink& link, int wire) {
  std::vector<std::uint8_t> got;
  link.on_receive([&](HostTime, std::span<const std::uint8_t> b) { got.insert(got.end(), b.begin(), b.end()); });
  const std::uint8_t reply[] = {7, 1, 0};
  REQUIRE(::write(wire, reply, sizeof reply) == static_cast<ssize_t>(sizeof reply));
  for (int i = 0; i < 50 && got.size() < 3; ++i) {
    link.poll(milliseconds(20));
  }
  CHECK(got == std::vector<std::uint8_t>{7, 1, 0});
}

}  // namespace

TEST_CASE("serial link on an FTDI bridge: ASYNC_LOW_LATENCY lowers the latency timer to 1 ms, both in the provenance") {
  Testbed bed;
  BridgeDriver driver;
  test::IoctlHandlerThread io(bed.bed, "/dev/ttyUSB0", &BridgeDriver::on_ioctl, &driver);
  REQUIRE(io.attached());
  REQUIRE(latency_timer() == 16);

  FixedClock clock;
  LogCapture log;
  SerialLink link("/dev/ttyUSB0", 460'800, clock);
  CHECK(driver.sets == 1);
  CHECK((driver.flags & ASYNC_LOW_LATENCY) != 0);
  CHECK(latency_timer() == 1);  // the bridge's own attribute, as the driver left it
  const auto& s = link.latency_settings();
  CHECK(s.low_latency);
  CHECK(s.latency_timer_was_ms == 16);
  CHECK(s.latency_timer_ms == 1);
  CHECK(s.usb_device == "1-1 (0403:6001)");
  CHECK(s.warning.empty());
  CHECK(log.text().empty());
  const auto p = link.provenance();
  CHECK(p["link"] == "serial:/dev/ttyUSB0");
  CHECK(p["baud"] == 460800);
  CHECK(p["low_latency"] == true);
  CHECK(p["latency_timer_ms"] == 1);
  CHECK(p["latency_timer_was_ms"] == 16);
  CHECK(p["usb_device"] == "1-1 (0403:6001)");
  CHECK_FALSE(p.contains("warning"));
  check_bytes_flow(link, bed.wire());
  link.close();
  io.stop();
}

TEST_CASE("serial link on a bridge whose driver keeps its timer (current ftdi_sio): it is lowered through sysfs") {
  Testbed bed;
  BridgeDriver driver;
  driver.ties_timer = false;
  test::IoctlHandlerThread io(bed.bed, "/dev/ttyUSB0", &BridgeDriver::on_ioctl, &driver);
  REQUIRE(io.attached());
  FixedClock clock;
  SerialLink link("/dev/ttyUSB0", 460'800, clock);
  CHECK((driver.flags & ASYNC_LOW_LATENCY) != 0);
  CHECK(latency_timer() == 1);
  CHECK(link.latency_settings().latency_timer_was_ms == 16);
  CHECK(link.latency_settings().latency_timer_ms == 1);
  CHECK(link.latency_settings().warning.empty());
  link.close();
  io.stop();
}

TEST_CASE("serial link: a latency timer this user may not lower is warned about; the pty's refusal is no error") {
  Testbed bed;  // no ioctl handler: the pseudo-terminal itself refuses TIOCGSERIAL/TIOCSSERIAL
  REQUIRE(::chmod(bed.real_path(kLatencyTimer).c_str(), 0444) == 0);
  FixedClock clock;
  LogCapture log;
  std::optional<SerialLink> link;
  {
    WithoutDacOverride as_a_bench_user;
    link.emplace("/dev/ttyUSB0", 460'800, clock);
  }
  CHECK(latency_timer() == 16);
  const auto& s = link->latency_settings();
  CHECK_FALSE(s.low_latency);
  CHECK_THAT(s.low_latency_error, Catch::Contains("TIOCGSERIAL") && Catch::Contains(std::strerror(ENOTTY)));
  CHECK(s.latency_timer_was_ms == 16);
  CHECK(s.latency_timer_ms == 16);
  CHECK_THAT(s.warning, Catch::Contains("latency timer stays 16 ms") && Catch::Contains(kLatencyTimer) &&
                            Catch::Contains(std::strerror(EACCES)) && Catch::Contains("udev rule"));
  CHECK_THAT(log.text(), Catch::Contains("[warning]") && Catch::Contains("latency timer stays 16 ms"));
  const auto p = link->provenance();
  CHECK(p["low_latency"] == false);
  CHECK(p["latency_timer_ms"] == 16);
  CHECK(p["warning"] == s.warning);
  // The link itself works: a slow bridge is a warning, not a failure.
  check_bytes_flow(*link, bed.wire());
}
