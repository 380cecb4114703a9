#pragma once
// Picks the fastest exchange of each burst (phc2sys -N): exchanges whose T1 lies within `span` of
// the first T1 of a burst belong to it. A burst is finished when all its exchanges are in, when an
// exchange of a later burst arrives, or when the caller flushes it (the next burst is due); its
// pick is the exchange with the shortest round trip. With a burst of 1 every exchange is its own
// pick, at once.

#include <cstddef>
#include <optional>
#include <vector>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

struct BurstPick {
  SyncExchange fastest;
  /// Every exchange of the burst, in arrival order (the fastest among them).
  std::vector<SyncExchange> members;
};

class BurstSelector {
 public:
  /// `burst` exchanges a burst, sent `gap` apart.
  BurstSelector(int burst, Duration gap);

  /// Takes one exchange; returns the bursts it finished (the previous one when it starts a new
  /// burst, and its own when it completes it), oldest first.
  std::vector<BurstPick> offer(const SyncExchange& exchange);
  /// Finishes the open burst, if any.
  std::optional<BurstPick> flush();
  void clear() { open_.clear(); }

 private:
  [[nodiscard]] BurstPick pick() const;

  std::size_t burst_;
  Duration span_;
  std::vector<SyncExchange> open_;
};

}  // namespace timerig::rig
