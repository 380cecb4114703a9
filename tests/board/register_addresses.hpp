#pragma once
// Addresses of the registers the board tests look at directly (RM0090 memory map), for peek().

#include <cstdint>

namespace timerig::test::board::address {
constexpr std::uintptr_t kTim2Psc = 0x4000'0028;
constexpr std::uintptr_t kPwrCr = 0x4000'7000;
constexpr std::uintptr_t kUsart1Brr = 0x4001'1008;
constexpr std::uintptr_t kGpioaPupdr = 0x4002'000C;
constexpr std::uintptr_t kRccCr = 0x4002'3800;
constexpr std::uintptr_t kRccPllcfgr = 0x4002'3804;
}  // namespace timerig::test::board::address
