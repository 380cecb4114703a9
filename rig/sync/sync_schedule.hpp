#pragma once
// How often the host exchanges timestamps with the rig by default: a burst of `burst` exchanges,
// `burst_gap` apart, `rate_hz` times a second. Of each burst only the fastest exchange reaches the
// estimator (BurstSelector): queueing only ever adds delay, so the exchange with the shortest round
// trip carries the smallest offset error, and a burst of four finds a short one four times as
// often as a single exchange does, at sixteen exchanges a second on the link.

#include "core/time/duration.hpp"

namespace timerig::rig {

struct SyncSchedule {
  double rate_hz = 4.0;
  int burst = 4;
  Duration burst_gap = milliseconds(5);
  /// Exchanges on the link per second.
  [[nodiscard]] double exchanges_per_s() const { return rate_hz * burst; }
};

/// The schedule `timerig sync` and the procedures that sync through the rig use unless told otherwise.
inline constexpr SyncSchedule kDefaultSyncSchedule{};

}  // namespace timerig::rig
