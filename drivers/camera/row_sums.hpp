#pragma once
// Sums of one row's samples in the layouts frames arrive in, read where they lie (no copy, no
// conversion): the LED detector's per-frame cost is these loops over the LED region. SSE2 where
// the machine has it, plain loops otherwise; every function reads only bytes that belong to the
// samples it sums (never past the last one), so a region at the very end of a buffer is safe.

#include <cstddef>
#include <cstdint>

namespace timerig::drivers::camera {

/// p[0] + p[1] + ... + p[n-1].
std::uint64_t sum_u8(const std::uint8_t* p, int n);
/// p[0] + p[2] + ... + p[2(n-1)]: luma of packed 4:2:2, one colour site of an 8-bit mosaic.
std::uint64_t sum_u8_every_other(const std::uint8_t* p, int n);
/// n little-endian 16-bit words from p.
std::uint64_t sum_u16(const std::uint8_t* p, int n);
/// Words 0, 2, ..., 2(n-1) from p (little-endian 16-bit): one colour site of a 16-bit mosaic.
std::uint64_t sum_u16_every_other(const std::uint8_t* p, int n);
/// The high 8 bits of pixels first, first + 2, ..., first + 2(n-1) of a MIPI CSI-2 RAW10 row
/// (groups of 4 pixels in 5 bytes: their high 8 bits, then one byte of their low 2 bits), of which
/// `row_bytes` bytes may be read. The low bits are left out: a quarter of an 8-bit DN each, below
/// the noise a row mean averages over, they sit in a fifth byte per group whose unpacking would
/// cost three times the whole high-byte sum.
std::uint64_t sum_raw10_high_every_other(const std::uint8_t* row, int first, int n, std::size_t row_bytes);

}  // namespace timerig::drivers::camera
