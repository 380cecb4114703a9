#include "simulated_registers.hpp"

#include <cstdio>
#include <cstdlib>

namespace timerig::stm32f4::simulated {
namespace {
RegisterFile* g_file = nullptr;
}  // namespace

void install(RegisterFile* file) { g_file = file; }

RegisterFile& installed() {
  if (g_file == nullptr) {
    std::fputs("board code touched a register with no simulated register file installed\n", stderr);
    std::abort();
  }
  return *g_file;
}

}  // namespace timerig::stm32f4::simulated
