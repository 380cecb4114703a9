#include "drivers/can/socketcan/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::can {

namespace {
std::string errno_text(int err) { return std::strerror(err); }

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
}  // namespace

bool socketcan_available(std::string* why_not) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    if (why_not != nullptr) {
      *why_not = fmt::format("socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: {}", errno_text(errno));
    }
    return false;
  }
  ::close(fd);
  return true;
}

SocketCanBus::SocketCanBus(std::string interface, const HostClock& clock)
    : interface_(std::move(interface)), clock_(clock) {
  fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd_ < 0) {
    throw DeviceError(
        fmt::format("socketcan: cannot open a CAN socket: {} (does this kernel have CAN?)", errno_text(errno)));
  }
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", interface_.c_str());
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    ::close(fd_);
    throw DeviceError(fmt::format("socketcan: no interface '{}': {}", interface_, errno_text(err)));
  }
  const int on = 1;
  // Kernel receive stamps: taken when the driver hands the frame to the stack, not when we read it.
  ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on));
  // Error frames carry the controller state changes (warning, passive, bus-off, restarted).
  // Our own frames come back once sent (flagged MSG_CONFIRM): their stamp is when a command left.
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof(on));
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask));
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int err = errno;
    ::close(fd_);
    throw DeviceError(fmt::format("socketcan: cannot bind to '{}': {}", interface_, errno_text(err)));
  }
  realtime_to_host_ns_ = clock_.now().ns() - clock_ns(CLOCK_REALTIME);
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

void SocketCanBus::send(const CanFrame& frame) {
  if (state_ == BusState::bus_off) {
    throw DeviceError(fmt::format("socketcan: {} is bus-off, cannot send", interface_), /*lost=*/true);
  }
  can_frame raw{};
  raw.can_id = frame.id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  if (frame.extended) {
    raw.can_id |= CAN_EFF_FLAG;
  }
  if (frame.remote) {
    raw.can_id |= CAN_RTR_FLAG;
  }
  raw.len = frame.len;
  std::memcpy(raw.data, frame.data.data(), frame.len);
  const ssize_t n = ::write(fd_, &raw, sizeof(raw));
  if (n != static_cast<ssize_t>(sizeof(raw))) {
    const int err = errno;
    if (err == ENOBUFS || err == EAGAIN) {
      ++counters_.dropped;  // transmit queue full: the frame is lost, like on a saturated bus
      return;
    }
    throw DeviceError(fmt::format("socketcan: write on {} failed: {}", interface_, errno_text(err)),
                      err == ENETDOWN || err == ENODEV);
  }
  ++counters_.frames_sent;
}

std::optional<CanFrame> SocketCanBus::receive() {
  if (rx_.empty()) {
    pump(Duration{0});
  }
  if (rx_.empty()) {
    return std::nullopt;
  }
  CanFrame f = rx_.front();
  rx_.pop_front();
  return f;
}

void SocketCanBus::set_filters(std::vector<CanFilter> filters) {
  std::vector<can_filter> raw;
  raw.reserve(filters.size());
  for (const auto& f : filters) {
    can_filter k{};
    k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0U);
    k.can_mask = f.mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
    raw.push_back(k);
  }
  // An empty filter list means "everything" in our interface; the kernel's default filter is that.
  if (raw.empty()) {
    can_filter all{};
    raw.push_back(all);
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw.data(),
                   static_cast<socklen_t>(raw.size() * sizeof(can_filter))) < 0) {
    throw DeviceError(fmt::format("socketcan: setting filters on {} failed: {}", interface_, errno_text(errno)));
  }
}

void SocketCanBus::pump(Duration max_wait) {
  pollfd pfd{fd_, POLLIN, 0};
  const int timeout_ms = static_cast<int>(max_wait.count() / 1000000);
  if (::poll(&pfd, 1, timeout_ms) <= 0) {
    return;
  }
  do {
    read_one();
    pfd.revents = 0;
  } while (::poll(&pfd, 1, 0) > 0 && (pfd.revents & POLLIN) != 0);
}

void SocketCanBus::read_one() {
  can_frame raw{};
  iovec iov{&raw, sizeof(raw)};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof(control);
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      return;
    }
    throw DeviceError(fmt::format("socketcan: read on {} failed: {}", interface_, errno_text(errno)),
                      errno == ENETDOWN || errno == ENODEV);
  }
  HostTime stamp = clock_.now();
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
      stamp = HostTime::from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec + realtime_to_host_ns_);
    }
  }
  if ((raw.can_id & CAN_ERR_FLAG) != 0U) {
    ++counters_.error_frames;
    handle_error_frame(raw.can_id & CAN_ERR_MASK, raw.data);
    return;
  }
  CanFrame f;
  f.extended = (raw.can_id & CAN_EFF_FLAG) != 0U;
  f.remote = (raw.can_id & CAN_RTR_FLAG) != 0U;
  f.id = raw.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.len = std::min<std::uint8_t>(raw.len, 8);
  std::memcpy(f.data.data(), raw.data, f.len);
  f.received = stamp;
  f.echo = (msg.msg_flags & MSG_CONFIRM) != 0;
  ++counters_.frames_received;
  rx_.push_back(f);
}

void SocketCanBus::handle_error_frame(std::uint32_t id, const std::uint8_t* data) {
  if ((id & CAN_ERR_BUSOFF) != 0U) {
    state_ = BusState::bus_off;
    return;
  }
  if ((id & CAN_ERR_RESTARTED) != 0U) {
    state_ = BusState::active;
    return;
  }
  if ((id & CAN_ERR_CRTL) != 0U) {
    const std::uint8_t ctrl = data[1];
    if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0U) {
      state_ = BusState::passive;
    } else if ((ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0U) {
      state_ = BusState::warning;
    } else if ((ctrl & CAN_ERR_CRTL_ACTIVE) != 0U) {
      state_ = BusState::active;
    }
  }
}

}  // namespace timerig::can
