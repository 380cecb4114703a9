#pragma once
// The system calls the SocketCAN backend makes on its raw CAN socket, behind a seam: the kernel's
// socket, or a script in tests (a kernel without CAN cannot show error frames, receive overflows
// or a full transmit queue). Calls return what the system call returns and set errno as it does.

#include <sys/socket.h>

#include <cstddef>
#include <memory>
#include <string>

#include "core/time/duration.hpp"

namespace timerig::can {

class CanSocket {
 public:
  virtual ~CanSocket() = default;
  /// setsockopt(2).
  virtual int set_option(int level, int name, const void* value, socklen_t size) = 0;
  /// recvmsg(2), never blocking: -1 with EAGAIN when nothing is queued.
  virtual ssize_t receive(msghdr* message) = 0;
  /// write(2) of one frame.
  virtual ssize_t send(const void* frame, std::size_t size) = 0;
  /// Waits at most `timeout` for something to read; true when it arrived.
  virtual bool wait_readable(Duration timeout) = 0;
  /// Waits before a send is retried: the interface's transmit queue was full (ENOBUFS), which no
  /// poll() reports, so this is a short pause no longer than `at_most`.
  virtual void pause_before_retry(Duration at_most) = 0;
};

/// A raw CAN socket bound to `interface` ("can0"). Throws DeviceError when the kernel has no CAN
/// support or the interface does not exist; the message says which.
std::unique_ptr<CanSocket> open_kernel_can_socket(const std::string& interface);

/// Whether this kernel can open a CAN socket at all (false with EAFNOSUPPORT), and why not.
bool socketcan_available(std::string* why_not);

}  // namespace timerig::can
