#pragma once
// Hand-built exchanges with exactly the offset and delays a test wants.

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig::testing {

/// An exchange sent at host time `t1` to a rig whose clock reads host + `offset`, with the given
/// one-way delays and a 40 us turnaround.
inline SyncExchange exchange_at(HostTime t1, Duration offset, Duration up, Duration down) {
  const Duration turnaround = microseconds(40);
  const RigTime t2 = RigTime::from_epoch(t1.since_epoch() + up + offset);
  return {t1, t2, t2 + turnaround, t1 + up + turnaround + down};
}

}  // namespace timerig::rig::testing
