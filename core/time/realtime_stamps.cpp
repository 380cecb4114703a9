#include "core/time/realtime_stamps.hpp"

#include <climits>

namespace timerig {

namespace {
std::int64_t ns_of(const timespec& ts) { return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec; }
}  // namespace

RealtimeReading SystemRealtimeClock::read() const {
  RealtimeReading best;
  std::int64_t best_width = INT64_MAX;
  for (int i = 0; i < 3; ++i) {
    const HostTime h0 = host_.now();
    timespec realtime{};
    clock_gettime(CLOCK_REALTIME, &realtime);
    const HostTime h1 = host_.now();
    const std::int64_t width = (h1 - h0).count();
    if (width < best_width) {
      best_width = width;
      best.host = h0 + Duration{width / 2};
      best.realtime_minus_host = Duration{ns_of(realtime) - best.host.ns()};
    }
  }
  return best;
}

HostTime host_time_from_realtime(const timespec& stamp, const RealtimeReading& before, const RealtimeReading& after) {
  const HostTime with_after = HostTime::from_ns(ns_of(stamp)) - after.realtime_minus_host;
  if (before.realtime_minus_host == after.realtime_minus_host) {
    return with_after;
  }
  const HostTime with_before = HostTime::from_ns(ns_of(stamp)) - before.realtime_minus_host;
  const auto within_call = [&](HostTime t) { return before.host <= t && t <= after.host; };
  if (within_call(with_after)) {
    return with_after;
  }
  if (within_call(with_before) || with_before < before.host) {
    return with_before;
  }
  return with_after;
}

}  // namespace timerig
