/* LD_PRELOAD interposers: open, ioctl, mmap, write and close of the whole process go through the
 * emulation first (emulator_api.h), which answers for the emulated device nodes and lets every
 * other call through to the C library. Kept in C so that the definitions match the C library's own
 * declarations exactly. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <fcntl.h>
#include <stdarg.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include "tests/v4l2_emulation/emulator_api.h"

typedef int (*open_fn)(const char*, int, ...);
typedef int (*openat_fn)(int, const char*, int, ...);
typedef int (*ioctl_fn)(int, unsigned long, ...);
typedef void* (*mmap_fn)(void*, size_t, int, int, int, off_t);
typedef int (*close_fn)(int);
typedef ssize_t (*write_fn)(int, const void*, size_t);

/* The next definition of `name` after this library (the C library's), looked up once; the POSIX
 * way to turn dlsym's object pointer into a function pointer. */
#define DEFINE_NEXT(fn, type, name)              \
  static type fn(void) {                         \
    static type next;                            \
    if (next == NULL) {                          \
      *(void**)(&next) = dlsym(RTLD_NEXT, name); \
    }                                            \
    return next;                                 \
  }

DEFINE_NEXT(next_open, open_fn, "open")
DEFINE_NEXT(next_open64, open_fn, "open64")
DEFINE_NEXT(next_openat, openat_fn, "openat")
DEFINE_NEXT(next_openat64, openat_fn, "openat64")
DEFINE_NEXT(next_ioctl, ioctl_fn, "ioctl")
DEFINE_NEXT(next_mmap, mmap_fn, "mmap")
DEFINE_NEXT(next_close, close_fn, "close")
DEFINE_NEXT(next_write, write_fn, "write")

static mode_t mode_of(int flags, va_list args) {
  return (flags & (O_CREAT | O_TMPFILE)) != 0 ? (mode_t)va_arg(args, int) : 0;
}

int timerig_emulation_real_open(const char* path, int flags, mode_t mode) { return next_open()(path, flags, mode); }

/* The emulated node at an absolute `path`, or the next open. */
static int open_with(open_fn next, const char* path, int flags, mode_t mode) {
  int handled = 0;
  const int fd = path != NULL && path[0] == '/' ? timerig_emulation_open(path, flags, &handled) : -1;
  return handled ? fd : next(path, flags, mode);
}

static int openat_with(openat_fn next, int dir, const char* path, int flags, mode_t mode) {
  int handled = 0;
  const int fd = path != NULL && path[0] == '/' ? timerig_emulation_open(path, flags, &handled) : -1;
  return handled ? fd : next(dir, path, flags, mode);
}

#define MODE(flags)              \
  mode_t mode;                   \
  {                              \
    va_list args;                \
    va_start(args, flags);       \
    mode = mode_of(flags, args); \
    va_end(args);                \
  }

int open(const char* path, int flags, ...) {
  MODE(flags)
  return open_with(next_open(), path, flags, mode);
}

int open64(const char* path, int flags, ...) {
  MODE(flags)
  return open_with(next_open64(), path, flags, mode);
}

int __open_2(const char* path, int flags) { return open_with(next_open(), path, flags, 0); }
int __open64_2(const char* path, int flags) { return open_with(next_open64(), path, flags, 0); }

int openat(int dir, const char* path, int flags, ...) {
  MODE(flags)
  return openat_with(next_openat(), dir, path, flags, mode);
}

int openat64(int dir, const char* path, int flags, ...) {
  MODE(flags)
  return openat_with(next_openat64(), dir, path, flags, mode);
}

int ioctl(int fd, unsigned long request, ...) {
  va_list args;
  va_start(args, request);
  void* arg = va_arg(args, void*);
  va_end(args);
  int handled = 0;
  const int r = timerig_emulation_ioctl(fd, request, arg, &handled);
  return handled ? r : next_ioctl()(fd, request, arg);
}

void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  int handled = 0;
  void* r = timerig_emulation_mmap(addr, length, prot, flags, fd, offset, &handled);
  return handled ? r : next_mmap()(addr, length, prot, flags, fd, offset);
}

void* mmap64(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  return mmap(addr, length, prot, flags, fd, offset);
}

int close(int fd) {
  int handled = 0;
  timerig_emulation_close(fd, &handled); /* tears the device down; the fd itself is a real one */
  return next_close()(fd);
}

ssize_t write(int fd, const void* data, size_t length) {
  int handled = 0;
  const ssize_t r = timerig_emulation_write(fd, data, length, &handled);
  return handled ? r : next_write()(fd, data, length);
}
