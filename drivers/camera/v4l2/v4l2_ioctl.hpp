#pragma once
// ioctl() on a V4L2 node, retried when a signal interrupts it.

#include <sys/ioctl.h>

#include <cerrno>

namespace timerig::drivers::camera {

inline int xioctl(int fd, unsigned long request, void* arg) {
  int r = 0;
  do {
    r = ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

}  // namespace timerig::drivers::camera
