#pragma once
// Kernel stamps taken on CLOCK_REALTIME (PPS events, socket receive stamps) brought onto the
// canonical host clock. CLOCK_REALTIME is stepped (an NTP step, a leap second) and slewed, so an
// offset measured once at open is wrong from the first step on: each stamp is converted with the
// offset read around the call that returned it.

#include <ctime>

#include "core/time/clock.hpp"

namespace timerig {

/// One reading of CLOCK_REALTIME against the host clock.
struct RealtimeReading {
  HostTime host{};                  ///< the host clock at the reading
  Duration realtime_minus_host{0};  ///< CLOCK_REALTIME - host time at that instant
};

/// Reads CLOCK_REALTIME against the host clock: the system's, or a scripted one in tests.
class RealtimeClock {
 public:
  virtual ~RealtimeClock() = default;
  [[nodiscard]] virtual RealtimeReading read() const = 0;
};

/// CLOCK_REALTIME read between two readings of the host clock (the narrowest of three brackets).
class SystemRealtimeClock final : public RealtimeClock {
 public:
  explicit SystemRealtimeClock(const HostClock& host) : host_(host) {}
  [[nodiscard]] RealtimeReading read() const override;

 private:
  const HostClock& host_;
};

/// The host time of a CLOCK_REALTIME stamp returned by a call that the readings `before` and
/// `after` bracket. When the offset changed in between (the clock was stepped during the call),
/// the stamp was taken on one side of the step: the offset that places it inside the call is the
/// right one, and a stamp older than the call (queued before it began) takes `before`'s.
HostTime host_time_from_realtime(const timespec& stamp, const RealtimeReading& before, const RealtimeReading& after);

}  // namespace timerig
