#include "rig/qemu/stream_socket_link.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace timerig::rig::host {

int connect_unix_socket(const std::string& path, Duration timeout) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    return -1;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      return -1;
    }
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0) {
      return fd;
    }
    ::close(fd);
    if (std::chrono::steady_clock::now() >= deadline) {
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::unique_ptr<StreamSocketLink> StreamSocketLink::connect_unix(const std::string& path, const HostClock& clock,
                                                                 Duration connect_timeout) {
  const int fd = connect_unix_socket(path, connect_timeout);
  if (fd < 0) {
    throw DeviceError("socket:" + path + ": cannot connect: " + std::strerror(errno));
  }
  return std::make_unique<StreamSocketLink>(fd, "socket:" + path, clock);
}

StreamSocketLink::StreamSocketLink(int fd, std::string name, const HostClock& clock)
    : fd_(fd), name_(std::move(name)), clock_(clock) {}

StreamSocketLink::~StreamSocketLink() { close(); }

void StreamSocketLink::do_write(std::span<const std::uint8_t> bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      const std::string why = std::string("write failed: ") + std::strerror(errno);
      mark_lost(why);
      throw DeviceError(name_ + ": " + why, true);
    }
    done += static_cast<std::size_t>(n);
  }
}

void StreamSocketLink::do_poll(Duration max_wait) {
  pollfd p{fd_, POLLIN, 0};
  const int timeout_ms = static_cast<int>(std::max<std::int64_t>(0, (max_wait.count() + 999'999) / 1'000'000));
  int ready = ::poll(&p, 1, timeout_ms);
  while (ready > 0 && is_open()) {
    std::uint8_t buffer[512];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, MSG_DONTWAIT);
    const HostTime arrival = clock_.now();
    if (n > 0) {
      deliver(arrival, std::span<const std::uint8_t>(buffer, static_cast<std::size_t>(n)));
    } else if (n == 0) {
      mark_lost("the other end closed the connection");
      return;
    } else if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
      return;
    } else {
      mark_lost(std::string("read failed: ") + std::strerror(errno));
      return;
    }
    ready = ::poll(&p, 1, 0);
  }
}

void StreamSocketLink::do_close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

}  // namespace timerig::rig::host
