#include "rig/sync/error_bound.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include "rig/sync/offset_sample.hpp"

namespace timerig::rig {

void SyncErrorBound::add(const SyncExchange& exchange) {
  const Duration rtt = exchange.rtt();
  if (rtt < Duration{0}) {
    return;  // stamps of two counter epochs or corrupt data: it bounds nothing
  }
  exchanges_.push_back({exchange.midpoint().ns(), static_cast<double>(offset_sample_ns(exchange)),
                        0.5 * static_cast<double>(rtt.count())});
  while (!exchanges_.empty() && exchanges_.back().mid_ns - exchanges_.front().mid_ns > config_.horizon.count()) {
    exchanges_.pop_front();
  }
}

std::optional<Duration> SyncErrorBound::at(const SyncEstimate& estimate, HostTime t) const {
  if (estimate.empty || exchanges_.empty()) {
    return std::nullopt;
  }
  const double rate_spread = config_.rate_sigmas * estimate.model.rate_sigma();
  // Truncated T2 and T3 put the sample up to a tick early and the round trip up to a tick off.
  const double resolution = 1.5 * static_cast<double>(config_.resolution.count());
  double best = std::numeric_limits<double>::infinity();
  for (const Kept& k : exchanges_) {
    const HostTime mid = HostTime::from_ns(k.mid_ns);
    const double predicted = static_cast<double>(estimate.model.offset_at(mid).count());
    const double dispersion = rate_spread * std::abs(static_cast<double>(t.ns() - k.mid_ns));
    best = std::min(best, k.half_rtt_ns + std::abs(k.sample_ns - predicted) + dispersion + resolution);
  }
  return Duration{static_cast<std::int64_t>(std::ceil(best))};
}

}  // namespace timerig::rig
