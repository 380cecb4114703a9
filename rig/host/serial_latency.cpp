#include "rig/host/serial_latency.hpp"

#include <linux/serial.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

namespace timerig::rig::host {

namespace fs = std::filesystem;

namespace {

std::optional<std::string> read_attribute(const fs::path& file) {
  std::ifstream in(file);
  std::string value;
  if (!(in >> value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<int> read_number(const fs::path& file) {
  const auto text = read_attribute(file);
  if (!text) {
    return std::nullopt;
  }
  try {
    return std::stoi(*text);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// Writes `value` to a sysfs attribute; returns the errno of a refusal, 0 when written.
int write_attribute(const fs::path& file, const std::string& value) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (f == nullptr) {
    return errno;
  }
  const bool written = std::fputs(value.c_str(), f) >= 0;
  const int err = errno;
  // sysfs reports the store method's refusal when the write is flushed.
  if (std::fclose(f) != 0 || !written) {
    return err != 0 ? err : EIO;
  }
  return 0;
}

/// The sysfs directory of the character device at `path` (following /dev/serial/by-id links).
std::optional<fs::path> sysfs_device_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) {
    return std::nullopt;
  }
  const fs::path link = fmt::format("/sys/dev/char/{}:{}", major(st.st_rdev), minor(st.st_rdev));
  std::error_code ec;
  const fs::path target = fs::read_symlink(link, ec);
  if (ec) {
    return std::nullopt;
  }
  return (link.parent_path() / target).lexically_normal();
}

void set_low_latency(int fd, SerialLatencySettings& s) {
  serial_struct serial{};
  if (::ioctl(fd, TIOCGSERIAL, &serial) != 0) {
    s.low_latency_error = fmt::format("TIOCGSERIAL: {}", std::strerror(errno));
    return;
  }
  if ((serial.flags & ASYNC_LOW_LATENCY) == 0) {
    serial.flags |= ASYNC_LOW_LATENCY;
    if (::ioctl(fd, TIOCSSERIAL, &serial) != 0) {
      s.low_latency_error = fmt::format("TIOCSSERIAL: {}", std::strerror(errno));
      return;
    }
  }
  s.low_latency = true;
}

}  // namespace

nlohmann::json SerialLatencySettings::to_json() const {
  nlohmann::json j;
  j["low_latency"] = low_latency;
  if (!low_latency_error.empty()) {
    j["low_latency_error"] = low_latency_error;
  }
  if (!usb_device.empty()) {
    j["usb_device"] = usb_device;
  }
  j["latency_timer_ms"] = latency_timer_ms ? nlohmann::json(*latency_timer_ms) : nlohmann::json(nullptr);
  if (latency_timer_was_ms) {
    j["latency_timer_was_ms"] = *latency_timer_was_ms;
  }
  if (!warning.empty()) {
    j["warning"] = warning;
  }
  return j;
}

SerialLatencySettings lower_serial_latency(int fd, const std::string& path) {
  SerialLatencySettings s;
  // The bridge's own timer is found from the tty's device upwards, up to the USB device it is part
  // of (an FTDI port has it on its usb-serial port device, between the tty and the interface).
  const auto device = sysfs_device_of(path);
  if (device) {
    for (fs::path dir = *device; dir.has_relative_path() && dir != "/sys/devices"; dir = dir.parent_path()) {
      if (s.latency_timer_path.empty() && fs::exists(dir / "latency_timer")) {
        s.latency_timer_path = (dir / "latency_timer").string();
      }
      if (fs::exists(dir / "idVendor")) {
        s.usb_device =
            fmt::format("{} ({}:{})", dir.filename().string(), read_attribute(dir / "idVendor").value_or("?"),
                        read_attribute(dir / "idProduct").value_or("?"));
        break;
      }
    }
  }
  if (!s.latency_timer_path.empty()) {
    s.latency_timer_was_ms = read_number(s.latency_timer_path);
  }
  set_low_latency(fd, s);
  if (s.latency_timer_path.empty()) {
    return s;  // not a bridge with a latency timer (CDC-ACM, a built-in UART, a pseudo-terminal)
  }
  s.latency_timer_ms = read_number(s.latency_timer_path);  // ASYNC_LOW_LATENCY may have lowered it
  int refused = 0;
  if (!s.latency_timer_ms || *s.latency_timer_ms > kWantedLatencyTimerMs) {
    refused = write_attribute(s.latency_timer_path, std::to_string(kWantedLatencyTimerMs));
    s.latency_timer_ms = read_number(s.latency_timer_path);
  }
  if (!s.latency_timer_ms || *s.latency_timer_ms > kWantedLatencyTimerMs) {
    const std::string now = s.latency_timer_ms ? fmt::format("{} ms", *s.latency_timer_ms) : "unreadable";
    const int held_ms = s.latency_timer_ms.value_or(16);
    s.warning = fmt::format(
        "serial:{}: the USB-UART bridge's latency timer stays {} ({}{}): the bridge holds each short reply up to "
        "{} ms, which delays every rig reply and biases the clock-sync offset by up to {:.1f} ms; install the udev "
        "rule from the README's rig section (it sets the timer to 1 ms and gives the group write access), or write "
        "1 to that file as root",
        path, now, s.latency_timer_path, refused != 0 ? fmt::format(": {}", std::strerror(refused)) : "", held_ms,
        held_ms / 2.0);
  }
  return s;
}

}  // namespace timerig::rig::host
