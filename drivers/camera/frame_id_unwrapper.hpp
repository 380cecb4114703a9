#pragma once
// Device frame counters are narrow and wrap (GigE Vision 1.x block ids are 16 bits and skip 0:
// 65535 -> 1). The unwrapper extends them into a 64-bit id that keeps increasing, so a gap is a
// dropped frame and a repeat is a duplicate, across any number of wraps.

#include <cstdint>
#include <optional>

namespace timerig::drivers::camera {

class FrameIdUnwrapper {
 public:
  /// Raw ids run over [first, last] and wrap from last back to first.
  FrameIdUnwrapper(std::uint64_t first, std::uint64_t last) : first_(first), span_(last - first + 1) {}

  /// The extended id of `raw`. A step backwards by more than half the span is taken as a wrap; a
  /// smaller step backwards is a late or repeated frame and maps below the last id.
  std::uint64_t extend(std::uint64_t raw) {
    const std::uint64_t pos = raw - first_;
    if (!started_) {
      started_ = true;
      last_ = pos;
      return last_;
    }
    const std::uint64_t last_pos = last_ % span_;
    std::int64_t step = static_cast<std::int64_t>(pos) - static_cast<std::int64_t>(last_pos);
    const auto half = static_cast<std::int64_t>(span_ / 2);
    if (step < -half) {
      step += static_cast<std::int64_t>(span_);
    } else if (step > half) {
      step -= static_cast<std::int64_t>(span_);
    }
    const std::uint64_t id = last_ + static_cast<std::uint64_t>(step);
    if (step > 0) {
      last_ = id;
    }
    return id;
  }

 private:
  std::uint64_t first_;
  std::uint64_t span_;
  std::uint64_t last_ = 0;
  bool started_ = false;
};

/// Frames a device counted but never delivered: the gaps between consecutive (extended) frame ids.
class DropCounter {
 public:
  /// The frames missing just before `id`; a repeat or a late frame counts none.
  std::uint64_t add(std::uint64_t id) {
    std::uint64_t missing = 0;
    if (last_ && id > *last_ + 1) {
      missing = id - *last_ - 1;
    }
    if (!last_ || id > *last_) {
      last_ = id;
    }
    return missing;
  }
  /// A new stream: its numbering starts afresh.
  void restart() { last_.reset(); }

 private:
  std::optional<std::uint64_t> last_;
};

}  // namespace timerig::drivers::camera
