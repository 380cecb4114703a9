#pragma once
// The raw offset sample of one exchange, in integer nanoseconds, without ever subtracting stamps of
// two domains as stamps: each side's pair is reduced to a duration first.
//
//   T2 = T1 + d_up + offset,  T3 = T4 - d_down + offset
//   => ((T2 - T1) + (T3 - T4)) / 2 = offset + (d_up - d_down) / 2
//
// The error of a sample is half the path asymmetry; with non-negative queueing delays it is bounded
// by half the RTT in excess of the path's minimum, which is what every estimator here exploits.

#include <cstdint>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

/// (rig time - host time) measured by one exchange, in ns.
inline std::int64_t offset_sample_ns(const SyncExchange& e) {
  return ((e.t2.ns() - e.t1.ns()) + (e.t3.ns() - e.t4.ns())) / 2;
}

/// A model that says "rig = host + offset_ns + rate * (t - at)" around host time `at`.
inline ClockModel<domain::Host, domain::Rig> model_at(HostTime at, double offset_ns, double rate, Duration offset_sigma,
                                                      double rate_sigma) {
  return {at, RigTime::from_ns(at.ns() + static_cast<std::int64_t>(std::llround(offset_ns))), rate, offset_sigma,
          rate_sigma};
}

}  // namespace timerig::rig
