#include "semihosting.hpp"

namespace timerig::stm32f4::semihosting {
namespace {

constexpr uint32_t kSysWrite0 = 0x04;
constexpr uint32_t kSysTime = 0x11;
constexpr uint32_t kSysExitExtended = 0x20;
constexpr uint32_t kAdpStoppedApplicationExit = 0x20026;

uint32_t call(uint32_t op, const void* arg) {
  register uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write(const char* text) { call(kSysWrite0, text); }

uint32_t time_s() { return call(kSysTime, nullptr); }

void exit(uint32_t code) {
  // The extended form carries the exit code; the plain SYS_EXIT on 32-bit ARM only tells
  // "success" from "failure".
  const uint32_t block[2] = {kAdpStoppedApplicationExit, code};
  call(kSysExitExtended, block);
  while (true) {
  }
}

}  // namespace timerig::stm32f4::semihosting
