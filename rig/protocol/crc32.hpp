#pragma once
// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF), the same
// checksum zlib and Ethernet compute, so captured frames can be checked with stock tools.
// Freestanding: the 1 KiB table is built at compile time and lives in flash on the MCU.

#include <stddef.h>
#include <stdint.h>

namespace timerig::rig::protocol {

namespace detail {
struct Crc32Table {
  uint32_t entry[256];
};
constexpr Crc32Table make_crc32_table() {
  Crc32Table table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) {
      c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1U) : c >> 1U;
    }
    table.entry[i] = c;
  }
  return table;
}
inline constexpr Crc32Table kCrc32Table = make_crc32_table();
}  // namespace detail

/// Continues a CRC over more bytes: crc32_update(crc32_update(0, a), b) == crc32(a ++ b).
constexpr uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t length) {
  uint32_t c = ~crc;
  for (size_t i = 0; i < length; ++i) {
    c = detail::kCrc32Table.entry[(c ^ data[i]) & 0xFFU] ^ (c >> 8U);
  }
  return ~c;
}

constexpr uint32_t crc32(const uint8_t* data, size_t length) { return crc32_update(0, data, length); }

// The standard check value of CRC-32 over "123456789".
namespace detail {
constexpr uint32_t crc32_check() {
  const uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  return crc32(digits, sizeof digits);
}
static_assert(crc32_check() == 0xCBF43926U, "CRC-32 check value");
}  // namespace detail

}  // namespace timerig::rig::protocol
