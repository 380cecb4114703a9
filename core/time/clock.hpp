#pragma once
// A clock is something you are handed, never something you reach for: so a mocked session runs on
// simulated time and a test decides what time it is.

#include <ctime>

#include "core/time/timestamp.hpp"

namespace timerig {

template <class Domain>
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual Timestamp<Domain> now() const = 0;
};

using HostClock = Clock<domain::Host>;

/// The real canonical clock: CLOCK_MONOTONIC, the clock the kernel stamps V4L2 buffers, PPS and
/// gpiod events with, so stamps from those interfaces land in the same domain without conversion.
class MonotonicHostClock final : public HostClock {
 public:
  [[nodiscard]] HostTime now() const override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return HostTime::from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec);
  }
};

/// Converts a kernel timespec known to be on CLOCK_MONOTONIC into a host stamp.
inline HostTime host_time_from_timespec(const timespec& ts) {
  return HostTime::from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec);
}

}  // namespace timerig
