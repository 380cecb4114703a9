#pragma once
// The transfer CRC of multi-frame UAVCAN v0 transfers: CRC-16-CCITT (polynomial 0x1021, initial
// value 0xFFFF, no reflection, no final xor), first fed the data type signature as eight
// little-endian bytes, then the payload. It is sent little-endian in the first frame.

#include <cstdint>
#include <span>

namespace timerig::can::dronecan {

class TransferCrc {
 public:
  explicit TransferCrc(std::uint64_t data_type_signature) {
    for (unsigned shift = 0; shift < 64; shift += 8) {
      add(static_cast<std::uint8_t>(data_type_signature >> shift));
    }
  }
  void add(std::uint8_t byte) {
    value_ = static_cast<std::uint16_t>(value_ ^ (static_cast<std::uint16_t>(byte) << 8U));
    for (int i = 0; i < 8; ++i) {
      value_ = (value_ & 0x8000U) != 0U ? static_cast<std::uint16_t>((value_ << 1U) ^ 0x1021U)
                                        : static_cast<std::uint16_t>(value_ << 1U);
    }
  }
  void add(std::span<const std::uint8_t> bytes) {
    for (const auto b : bytes) {
      add(b);
    }
  }
  [[nodiscard]] std::uint16_t value() const { return value_; }

 private:
  std::uint16_t value_ = 0xFFFF;
};

}  // namespace timerig::can::dronecan
