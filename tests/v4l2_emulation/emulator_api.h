/* The emulated devices' entry points, called by the C interposers (interpose.c) for every open,
 * ioctl, mmap and close of the process. Each sets *handled when the call was about an emulated
 * device; otherwise the interposer passes the call on to the C library. */
#ifndef TIMERIG_TESTS_V4L2_EMULATION_EMULATOR_API_H
#define TIMERIG_TESTS_V4L2_EMULATION_EMULATOR_API_H

#include <stddef.h>
#include <sys/types.h>

#ifdef __cplusplus
extern "C" {
#endif

int timerig_emulation_open(const char* path, int flags, int* handled);
int timerig_emulation_ioctl(int fd, unsigned long request, void* arg, int* handled);
void* timerig_emulation_mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset, int* handled);
int timerig_emulation_close(int fd, int* handled);
ssize_t timerig_emulation_write(int fd, const void* data, size_t length, int* handled);

/* The C library's open, for the emulation's own files (the rig's pseudo-terminal). */
int timerig_emulation_real_open(const char* path, int flags, mode_t mode);

#ifdef __cplusplus
}
#endif

#endif
