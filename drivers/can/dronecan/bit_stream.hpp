#pragma once
// UAVCAN v0 (DroneCAN) bit packing. Fields follow each other with no padding. A field's value is
// taken as little-endian bytes; a final partial byte keeps its bits in its high end; those bits are
// then laid into the stream most-significant bit first. So an int14 of 0x1FFF is 0xFF then 0b111111
// in the next byte's top six bits.

#include <cstdint>
#include <span>
#include <vector>

namespace timerig::can::dronecan {

class BitWriter {
 public:
  /// Appends the low `bits` (1..64) of `value`.
  void write_unsigned(std::uint64_t value, unsigned bits);
  /// Appends a two's-complement signed value of `bits` width (the value is truncated, not saturated).
  void write_signed(std::int64_t value, unsigned bits) { write_unsigned(static_cast<std::uint64_t>(value), bits); }
  void write_float16(float value);
  [[nodiscard]] std::size_t bit_length() const { return bits_; }
  /// The payload, padded with zero bits to whole bytes.
  [[nodiscard]] const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t bits_ = 0;
};

class BitReader {
 public:
  explicit BitReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  /// Reads `bits` (1..64); false if the payload ends first (the value is then unset).
  bool read_unsigned(unsigned bits, std::uint64_t& out);
  bool read_signed(unsigned bits, std::int64_t& out);
  bool read_float16(float& out);
  [[nodiscard]] std::size_t bits_left() const { return bytes_.size() * 8 - offset_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t offset_ = 0;
};

/// IEEE 754 binary16 conversions (round to nearest even; overflow to infinity; NaN kept).
std::uint16_t float_to_half(float value);
float half_to_float(std::uint16_t half);

}  // namespace timerig::can::dronecan
