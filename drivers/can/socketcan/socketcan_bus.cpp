#include "drivers/can/socketcan/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::can {

namespace {
std::string errno_text(int err) { return std::strerror(err); }
}  // namespace

SocketCanOptions parse_socketcan_options(const config::ConfigNode& node) {
  SocketCanOptions o;
  o.interface = node.string_or("interface", o.interface);
  o.send_timeout = from_milliseconds(node.number_or("send_timeout_ms", 10.0, config::Range::positive()));
  return o;
}

SocketCanBus::SocketCanBus(const SocketCanOptions& options, const HostClock& clock)
    : SocketCanBus(options, open_kernel_can_socket(options.interface), clock,
                   std::make_unique<SystemRealtimeClock>(clock)) {}

SocketCanBus::SocketCanBus(const SocketCanOptions& options, std::unique_ptr<CanSocket> socket, const HostClock& clock,
                           std::unique_ptr<RealtimeClock> realtime)
    : options_(options), socket_(std::move(socket)), clock_(clock), realtime_(std::move(realtime)) {
  const int on = 1;
  // Kernel receive stamps: taken when the driver hands the frame to the stack, not when we read it.
  enable(SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on), "kernel receive stamps (SO_TIMESTAMPNS)");
  // Every frame carries the socket's count of frames dropped for a full receive queue.
  enable(SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on), "receive drop counts (SO_RXQ_OVFL)");
  // Our own frames come back once sent (flagged MSG_CONFIRM): their stamp is when a command left.
  enable(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof(on), "own-frame echoes (CAN_RAW_RECV_OWN_MSGS)");
  // Error frames carry the controller state changes (warning, passive, bus-off, restarted).
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  enable(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask), "error frames (CAN_RAW_ERR_FILTER)");
}

void SocketCanBus::enable(int level, int option, const void* value, socklen_t size, const char* what) {
  if (socket_->set_option(level, option, value, size) != 0) {
    throw DeviceError(fmt::format("socketcan: {}: cannot enable {}: {}", options_.interface, what, errno_text(errno)));
  }
}

void SocketCanBus::send(const CanFrame& frame) {
  if (state_ == BusState::bus_off) {
    throw DeviceError(fmt::format("socketcan: {} is bus-off, cannot send", options_.interface), /*lost=*/true);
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
  const HostTime deadline = clock_.now() + options_.send_timeout;
  for (;;) {
    if (socket_->send(&raw, sizeof(raw)) == static_cast<ssize_t>(sizeof(raw))) {
      ++counters_.frames_sent;
      return;
    }
    const int err = errno;
    if (err != ENOBUFS && err != EAGAIN) {
      throw DeviceError(fmt::format("socketcan: write on {} failed: {}", options_.interface, errno_text(err)),
                        err == ENETDOWN || err == ENODEV);
    }
    // The interface's transmit queue is full: frames ahead of ours are still waiting for the bus.
    const HostTime now = clock_.now();
    if (now >= deadline) {
      throw DeviceError(fmt::format(
          "socketcan: {}: the transmit queue stayed full for {:.1f} ms ({}): the bus is saturated or no other "
          "node acknowledges frames (are the ESCs powered, the bus terminated, the bitrate right?)",
          options_.interface, to_milliseconds(options_.send_timeout), errno_text(err)));
    }
    socket_->pause_before_retry(deadline - now);
  }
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
  if (socket_->set_option(SOL_CAN_RAW, CAN_RAW_FILTER, raw.data(),
                          static_cast<socklen_t>(raw.size() * sizeof(can_filter))) != 0) {
    throw DeviceError(
        fmt::format("socketcan: setting filters on {} failed: {}", options_.interface, errno_text(errno)));
  }
}

void SocketCanBus::pump(Duration max_wait) {
  // Read before waiting: the frames this pump reads were stamped after it (or queued before it).
  const RealtimeReading before = realtime_->read();
  if (!socket_->wait_readable(max_wait)) {
    return;
  }
  while (read_one(before)) {
  }
}

bool SocketCanBus::read_one(const RealtimeReading& before) {
  can_frame raw{};
  iovec iov{&raw, sizeof(raw)};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof(control);
  const ssize_t n = socket_->receive(&msg);
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK) {
      return false;
    }
    throw DeviceError(fmt::format("socketcan: read on {} failed: {}", options_.interface, errno_text(err)),
                      err == ENETDOWN || err == ENODEV);
  }
  const RealtimeReading after = realtime_->read();
  HostTime stamp = after.host;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) {
      continue;
    }
    if (c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
      stamp = host_time_from_realtime(ts, before, after);
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      // The socket's running count of frames dropped since it opened (a 32-bit counter that wraps).
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
      counters_.dropped += static_cast<std::uint32_t>(drops - kernel_drops_);
      kernel_drops_ = drops;
    }
  }
  if ((raw.can_id & CAN_ERR_FLAG) != 0U) {
    ++counters_.error_frames;
    handle_error_frame(raw.can_id & CAN_ERR_MASK, raw.data);
    return true;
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
  return true;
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
