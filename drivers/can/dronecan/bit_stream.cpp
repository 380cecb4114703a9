#include "drivers/can/dronecan/bit_stream.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace timerig::can::dronecan {

namespace {
// The value's bytes as the stream carries them: little-endian, a partial last byte left-aligned.
void value_to_storage(std::uint64_t value, unsigned bits, std::uint8_t (&storage)[8]) {
  for (unsigned i = 0; i < 8; ++i) {
    storage[i] = static_cast<std::uint8_t>(value >> (8U * i));
  }
  if (bits % 8U != 0U) {
    const unsigned last = bits / 8U;
    storage[last] = static_cast<std::uint8_t>((storage[last] & ((1U << (bits % 8U)) - 1U)) << (8U - bits % 8U));
  }
}
}  // namespace

void BitWriter::write_unsigned(std::uint64_t value, unsigned bits) {
  std::uint8_t storage[8];
  value_to_storage(value, bits, storage);
  for (unsigned j = 0; j < bits; ++j) {
    const unsigned bit = (storage[j / 8U] >> (7U - j % 8U)) & 1U;
    const std::size_t pos = bits_ + j;
    if (pos / 8 >= bytes_.size()) {
      bytes_.push_back(0);
    }
    bytes_[pos / 8] = static_cast<std::uint8_t>(bytes_[pos / 8] | (bit << (7U - pos % 8U)));
  }
  bits_ += bits;
}

void BitWriter::write_float16(float value) { write_unsigned(float_to_half(value), 16); }

bool BitReader::read_unsigned(unsigned bits, std::uint64_t& out) {
  if (bits == 0 || bits > 64 || bits > bits_left()) {
    return false;
  }
  std::uint8_t storage[8] = {};
  for (unsigned j = 0; j < bits; ++j) {
    const std::size_t pos = offset_ + j;
    const unsigned bit = (bytes_[pos / 8] >> (7U - pos % 8U)) & 1U;
    storage[j / 8U] = static_cast<std::uint8_t>(storage[j / 8U] | (bit << (7U - j % 8U)));
  }
  if (bits % 8U != 0U) {
    storage[bits / 8U] = static_cast<std::uint8_t>(storage[bits / 8U] >> (8U - bits % 8U));
  }
  std::uint64_t v = 0;
  for (unsigned i = 0; i < 8; ++i) {
    v |= static_cast<std::uint64_t>(storage[i]) << (8U * i);
  }
  out = v;
  offset_ += bits;
  return true;
}

bool BitReader::read_signed(unsigned bits, std::int64_t& out) {
  std::uint64_t u = 0;
  if (!read_unsigned(bits, u)) {
    return false;
  }
  if (bits < 64 && ((u >> (bits - 1U)) & 1U) != 0U) {
    u |= ~std::uint64_t{0} << bits;  // sign extension
  }
  out = static_cast<std::int64_t>(u);
  return true;
}

bool BitReader::read_float16(float& out) {
  std::uint64_t u = 0;
  if (!read_unsigned(16, u)) {
    return false;
  }
  out = half_to_float(static_cast<std::uint16_t>(u));
  return true;
}

std::uint16_t float_to_half(float value) {
  const auto f = std::bit_cast<std::uint32_t>(value);
  const std::uint32_t sign = (f >> 16U) & 0x8000U;
  const std::uint32_t exp = (f >> 23U) & 0xFFU;
  std::uint32_t mant = f & 0x7FFFFFU;
  if (exp == 0xFFU) {  // inf or NaN
    return static_cast<std::uint16_t>(sign | 0x7C00U | (mant != 0U ? 0x200U : 0U));
  }
  const int e = static_cast<int>(exp) - 127 + 15;
  if (e >= 31) {
    return static_cast<std::uint16_t>(sign | 0x7C00U);
  }
  if (e <= 0) {  // subnormal half (or zero)
    if (e < -10) {
      return static_cast<std::uint16_t>(sign);
    }
    mant |= 0x800000U;
    const unsigned shift = static_cast<unsigned>(14 - e);
    std::uint32_t half_mant = mant >> shift;
    const std::uint32_t rem = mant & ((1U << shift) - 1U);
    const std::uint32_t halfway = 1U << (shift - 1U);
    if (rem > halfway || (rem == halfway && (half_mant & 1U) != 0U)) {
      ++half_mant;
    }
    return static_cast<std::uint16_t>(sign | half_mant);
  }
  std::uint32_t h = (static_cast<std::uint32_t>(e) << 10U) | (mant >> 13U);
  const std::uint32_t rem = mant & 0x1FFFU;
  if (rem > 0x1000U || (rem == 0x1000U && (h & 1U) != 0U)) {
    ++h;  // may carry into the exponent, which is the correct rounding (up to infinity)
  }
  return static_cast<std::uint16_t>(sign | h);
}

float half_to_float(std::uint16_t half) {
  const std::uint32_t sign = static_cast<std::uint32_t>(half & 0x8000U) << 16U;
  const std::uint32_t exp = (half >> 10U) & 0x1FU;
  const std::uint32_t mant = half & 0x3FFU;
  std::uint32_t f = 0;
  if (exp == 0) {
    if (mant == 0) {
      f = sign;
    } else {
      const float v = std::ldexp(static_cast<float>(mant), -24);
      return (sign != 0U) ? -v : v;
    }
  } else if (exp == 0x1FU) {
    f = sign | 0x7F800000U | (mant << 13U);
  } else {
    f = sign | ((exp - 15U + 127U) << 23U) | (mant << 13U);
  }
  return std::bit_cast<float>(f);
}

}  // namespace timerig::can::dronecan
