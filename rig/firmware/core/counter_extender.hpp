#pragma once
// Extends a hardware counter that wraps (a 32-bit 1 MHz counter wraps every 71.6 minutes) to a
// 64-bit count that never does. The extender remembers the last reading; any other raw value
// (a capture register, a compare that fired) is placed at the extended count nearest to it, which is
// right as long as it lies within half a counter period of the last reading. The firmware reads the
// counter at least that often (every poll()).

#include <stdint.h>

namespace timerig::rig::firmware {

class CounterExtender {
 public:
  /// `bits`: width of the hardware counter, 1..32.
  explicit constexpr CounterExtender(uint8_t bits)
      : mask_(bits >= 32 ? 0xFFFFFFFFU : (1U << bits) - 1U), half_(bits >= 32 ? 0x80000000U : (1U << bits) / 2U) {}

  /// Takes a fresh reading of the counter and returns its extended value.
  constexpr uint64_t update(uint32_t raw) {
    raw &= mask_;
    last_ext_ += (raw - last_raw_) & mask_;
    last_raw_ = raw;
    return last_ext_;
  }

  /// The extended value of a raw stamp taken within half a period of the last update (before or after).
  [[nodiscard]] constexpr uint64_t extend(uint32_t raw) const {
    const uint32_t ahead = ((raw & mask_) - last_raw_) & mask_;
    if (ahead < half_) {
      return last_ext_ + ahead;
    }
    return last_ext_ - ((last_raw_ - (raw & mask_)) & mask_);
  }

  /// Re-anchors after the hardware counter was loaded with `raw` to stand for `ext`.
  constexpr void set(uint64_t ext, uint32_t raw) {
    last_raw_ = raw & mask_;
    last_ext_ = ext;
  }

  [[nodiscard]] constexpr uint32_t raw_of(uint64_t ext) const { return static_cast<uint32_t>(ext) & mask_; }
  [[nodiscard]] constexpr uint32_t mask() const { return mask_; }
  /// Half a counter period: the farthest ahead a compare can be armed unambiguously.
  [[nodiscard]] constexpr uint32_t half_period() const { return half_; }
  [[nodiscard]] constexpr uint64_t last() const { return last_ext_; }

 private:
  uint32_t mask_;
  uint32_t half_;
  uint32_t last_raw_ = 0;
  uint64_t last_ext_ = 0;
};

}  // namespace timerig::rig::firmware
