#pragma once
// ARM semihosting (the "Angel" interface, `bkpt 0xAB` on M-profile): lets a self-test under QEMU
// (`-semihosting-config enable=on,target=native`) print and return an exit code to its host. On a
// board without a debugger attached a semihosting call faults, so only the self-test image uses it.

#include <stdint.h>

namespace timerig::stm32f4::semihosting {

/// Writes a NUL-terminated string to the host's stdout (SYS_WRITE0).
void write(const char* text);
/// Seconds since the Unix epoch on the host's wall clock (SYS_TIME): an independent reference for
/// the rig clock's rate. (SYS_CLOCK is no use for that: QEMU answers it with its own CPU time.)
uint32_t time_s();
/// Ends the program with `code` as the host process's exit status (SYS_EXIT_EXTENDED).
[[noreturn]] void exit(uint32_t code);

}  // namespace timerig::stm32f4::semihosting
