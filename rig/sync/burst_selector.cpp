#include "rig/sync/burst_selector.hpp"

#include <algorithm>

#include "core/errors.hpp"

namespace timerig::rig {

BurstSelector::BurstSelector(int burst, Duration gap)
    // Half a gap of slack past the last exchange's send time: a host that sends a little late
    // keeps its exchange in its burst, and the next burst is a whole period away.
    : burst_(static_cast<std::size_t>(std::max(1, burst))), span_(gap * (std::max(1, burst) - 1) + gap / 2) {
  if (burst < 1) {
    throw BadInput("burst selector: a burst has at least one exchange");
  }
}

BurstPick BurstSelector::pick() const {
  const auto fastest =
      std::min_element(open_.begin(), open_.end(), [](const auto& a, const auto& b) { return a.rtt() < b.rtt(); });
  return {*fastest, open_};
}

std::vector<BurstPick> BurstSelector::offer(const SyncExchange& exchange) {
  std::vector<BurstPick> done;
  if (!open_.empty() && (exchange.t1 - open_.front().t1 > span_ || exchange.t1 < open_.front().t1)) {
    done.push_back(pick());
    open_.clear();
  }
  open_.push_back(exchange);
  if (open_.size() >= burst_) {
    done.push_back(pick());
    open_.clear();
  }
  return done;
}

std::optional<BurstPick> BurstSelector::flush() {
  if (open_.empty()) {
    return std::nullopt;
  }
  BurstPick p = pick();
  open_.clear();
  return p;
}

}  // namespace timerig::rig
