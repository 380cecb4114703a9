#include "drivers/can/socketcan/can_socket.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::can {

namespace {

class KernelCanSocket final : public CanSocket {
 public:
  explicit KernelCanSocket(const std::string& interface) {
    fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd_ < 0) {
      throw DeviceError(
          fmt::format("socketcan: cannot open a CAN socket: {} (does this kernel have CAN?)", std::strerror(errno)));
    }
    ifreq ifr{};
    std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", interface.c_str());
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
      const int err = errno;
      ::close(fd_);
      throw DeviceError(fmt::format("socketcan: no interface '{}': {}", interface, std::strerror(err)));
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
      const int err = errno;
      ::close(fd_);
      throw DeviceError(fmt::format("socketcan: cannot bind to '{}': {}", interface, std::strerror(err)));
    }
  }
  ~KernelCanSocket() override { ::close(fd_); }
  KernelCanSocket(const KernelCanSocket&) = delete;
  KernelCanSocket& operator=(const KernelCanSocket&) = delete;

  int set_option(int level, int name, const void* value, socklen_t size) override {
    return ::setsockopt(fd_, level, name, value, size);
  }
  ssize_t receive(msghdr* message) override { return ::recvmsg(fd_, message, MSG_DONTWAIT); }
  ssize_t send(const void* frame, std::size_t size) override { return ::write(fd_, frame, size); }
  bool wait_readable(Duration timeout) override {
    pollfd pfd{fd_, POLLIN, 0};
    const auto ms = static_cast<int>(std::max<std::int64_t>(0, timeout.count() / 1'000'000));
    return ::poll(&pfd, 1, ms) > 0 && (pfd.revents & POLLIN) != 0;
  }
  void pause_before_retry(Duration at_most) override {
    // A frame takes ~130 µs on a 1 Mbit/s bus: a pause of that order frees a queue slot.
    const std::int64_t ns = std::clamp<std::int64_t>(at_most.count(), 0, 200'000);
    const timespec pause{0, static_cast<long>(ns)};
    ::nanosleep(&pause, nullptr);
  }

 private:
  int fd_ = -1;
};

}  // namespace

std::unique_ptr<CanSocket> open_kernel_can_socket(const std::string& interface) {
  return std::make_unique<KernelCanSocket>(interface);
}

bool socketcan_available(std::string* why_not) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    if (why_not != nullptr) {
      *why_not = fmt::format("socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: {}", std::strerror(errno));
    }
    return false;
  }
  ::close(fd);
  return true;
}

}  // namespace timerig::can
