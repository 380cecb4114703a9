#include "rig/host/serial_link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

#include "core/device/access_hint.hpp"

namespace timerig::rig::host {
namespace {

speed_t termios_speed(std::uint32_t baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    default:
      throw BadInput("serial: no termios speed for " + std::to_string(baud) + " baud");
  }
}

}  // namespace

SerialLink::SerialLink(const std::string& path, std::uint32_t baud, const HostClock& clock)
    : path_(path), baud_(baud), byte_time_(nanoseconds(10'000'000'000LL / baud)), clock_(clock) {
  const speed_t speed = termios_speed(baud);
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    std::string why = std::strerror(err);
    if (err == EACCES || err == EPERM) {
      const std::string hint = device_access_hint(path);
      why += (hint.empty() ? "" : " (" + hint + ")") +
             std::string(": add this user to the device's group, or install the udev rule from the README");
    }
    throw DeviceError("serial:" + path + ": cannot open: " + why);
  }
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw DeviceError("serial:" + path + ": not a terminal: " + why);
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw DeviceError("serial:" + path + ": cannot configure: " + why);
  }
  ::tcflush(fd_, TCIOFLUSH);
  latency_ = lower_serial_latency(fd_, path_);
  if (!latency_.warning.empty()) {
    spdlog::warn("{}", latency_.warning);
  }
}

nlohmann::json SerialLink::provenance() const {
  nlohmann::json j = {{"link", name()}, {"baud", baud_}};
  j.update(latency_.to_json());
  return j;
}

SerialLink::~SerialLink() { close(); }

void SerialLink::do_write(std::span<const std::uint8_t> bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 10);
      continue;
    }
    if (n <= 0) {
      const std::string why = std::string("write failed: ") + std::strerror(errno);
      mark_lost(why);
      throw DeviceError(name() + ": " + why, true);
    }
    done += static_cast<std::size_t>(n);
  }
}

void SerialLink::do_poll(Duration max_wait) {
  pollfd p{fd_, POLLIN, 0};
  const int timeout_ms = static_cast<int>(std::max<std::int64_t>(0, (max_wait.count() + 999'999) / 1'000'000));
  int ready = ::poll(&p, 1, timeout_ms);
  while (ready > 0 && is_open()) {
    if ((p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
      mark_lost("the device went away (unplugged or reset)");
      return;
    }
    std::uint8_t buffer[512];
    const ssize_t n = ::read(fd_, buffer, sizeof buffer);
    const HostTime last_byte = clock_.now();
    if (n > 0) {
      // Pieces ending at each delimiter, stamped when that delimiter arrived.
      std::size_t begin = 0;
      for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
        const bool end = buffer[i] == 0 || i + 1 == static_cast<std::size_t>(n);
        if (!end) continue;
        const auto after = static_cast<std::int64_t>(static_cast<std::size_t>(n) - 1 - i);
        deliver(last_byte - byte_time_ * after, std::span<const std::uint8_t>(buffer + begin, i + 1 - begin));
        begin = i + 1;
      }
    } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      mark_lost(n == 0 ? "end of file" : std::string("read failed: ") + std::strerror(errno));
      return;
    } else {
      return;
    }
    ready = ::poll(&p, 1, 0);
  }
}

void SerialLink::do_close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

}  // namespace timerig::rig::host
