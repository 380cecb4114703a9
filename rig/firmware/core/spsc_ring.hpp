#pragma once
// A fixed-capacity single-producer/single-consumer ring: an interrupt pushes, the main loop pops.
// The indices are published with atomic acquire/release builtins so that on a Cortex-M (and on the
// host) the consumer never sees a slot before its contents. A push into a full ring is refused and
// counted, so the consumer learns how many items were lost.

#include <stddef.h>
#include <stdint.h>

namespace timerig::rig::firmware {

template <class T, uint32_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");

 public:
  /// Producer side. Returns false (and counts a drop) when full.
  bool push(const T& item) {
    const uint32_t head = __atomic_load_n(&head_, __ATOMIC_RELAXED);
    const uint32_t tail = __atomic_load_n(&tail_, __ATOMIC_ACQUIRE);
    if (head - tail >= Capacity) {
      __atomic_store_n(&dropped_, __atomic_load_n(&dropped_, __ATOMIC_RELAXED) + 1, __ATOMIC_RELAXED);
      return false;
    }
    slots_[head & (Capacity - 1)] = item;
    __atomic_store_n(&head_, head + 1, __ATOMIC_RELEASE);
    return true;
  }

  /// Consumer side. Returns false when empty.
  bool pop(T& out) {
    const uint32_t tail = __atomic_load_n(&tail_, __ATOMIC_RELAXED);
    const uint32_t head = __atomic_load_n(&head_, __ATOMIC_ACQUIRE);
    if (head == tail) {
      return false;
    }
    out = slots_[tail & (Capacity - 1)];
    __atomic_store_n(&tail_, tail + 1, __ATOMIC_RELEASE);
    return true;
  }

  /// Consumer side: discards everything queued (not counted as dropped).
  void clear() { __atomic_store_n(&tail_, __atomic_load_n(&head_, __ATOMIC_ACQUIRE), __ATOMIC_RELEASE); }

  [[nodiscard]] uint32_t size() const {
    return __atomic_load_n(&head_, __ATOMIC_ACQUIRE) - __atomic_load_n(&tail_, __ATOMIC_ACQUIRE);
  }
  /// Items refused because the ring was full, since construction.
  [[nodiscard]] uint32_t dropped() const { return __atomic_load_n(&dropped_, __ATOMIC_RELAXED); }
  static constexpr uint32_t capacity() { return Capacity; }

 private:
  T slots_[Capacity] = {};
  uint32_t head_ = 0;
  uint32_t tail_ = 0;
  uint32_t dropped_ = 0;
};

}  // namespace timerig::rig::firmware
