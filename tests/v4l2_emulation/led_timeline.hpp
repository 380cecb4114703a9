#pragma once
// The emulated LED on the host clock: pulses the rig firmware arms (each registered no earlier than
// the moment it is armed, so a frame rendered before that moment can never have missed it), read
// by the camera model as the light a row collects over its exposure. Shared by the rig's thread and
// the camera's thread.

#include <algorithm>
#include <cstdint>
#include <map>
#include <mutex>
#include <vector>

namespace timerig::test::v4l2_emulation {

class LedTimeline {
 public:
  struct Pulse {
    std::int64_t on_ns = 0;
    std::int64_t off_ns = 0;
  };

  /// Registers a pulse; returns its id (for withdraw()).
  std::uint64_t add(std::int64_t on_ns, std::int64_t off_ns) {
    std::lock_guard lock(mutex_);
    pulses_[next_] = {on_ns, off_ns};
    return next_++;
  }
  /// Withdraws a pulse that was disarmed before it fired.
  void withdraw(std::uint64_t id) {
    std::lock_guard lock(mutex_);
    pulses_.erase(id);
  }
  /// Seconds of full light over [t0_ns, t1_ns).
  [[nodiscard]] double integral(std::int64_t t0_ns, std::int64_t t1_ns) const {
    std::lock_guard lock(mutex_);
    std::int64_t lit = 0;
    for (const auto& [id, p] : pulses_) {
      lit += std::max<std::int64_t>(0, std::min(t1_ns, p.off_ns) - std::max(t0_ns, p.on_ns));
    }
    return static_cast<double>(lit) * 1e-9;
  }
  [[nodiscard]] std::vector<Pulse> pulses() const {
    std::lock_guard lock(mutex_);
    std::vector<Pulse> out;
    for (const auto& [id, p] : pulses_) {
      out.push_back(p);
    }
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::uint64_t, Pulse> pulses_;
  std::uint64_t next_ = 1;
};

}  // namespace timerig::test::v4l2_emulation
