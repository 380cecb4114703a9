#pragma once
// The rig's clock sync as the monitor's `rig-sync` adapter. Every exchange is checked against the
// estimate as it stood before that exchange was added (the estimator's one-step prediction): the
// residual is the exchange's offset sample minus that prediction, reported with the predicting
// estimate's uncertainty and converged flag, and with the exchange's own path allowance: half its
// round trip above the fastest seen, since a slow exchange's sample is off by up to that much
// without the estimate being wrong, plus the fastest exchanges' own queueing, which no round trip
// shows (the fastest is not delay-free, and the estimate leans on exchanges like it): taken as the
// spread of the fastest kFastest round trips. A rig reset shows as a residual against the pre-reset
// prediction; exchanges before any prediction report nothing.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "procedures/monitor/health_monitor.hpp"
#include "rig/host/rig_sync.hpp"

namespace timerig::procedures::live_adapters {

class RigSyncProbe {
 public:
  /// Called for every exchange that came back: its host arrival and round-trip time.
  using ExchangeSink = std::function<void(HostTime t4, Duration rtt)>;

  /// Observes `sync` from now on (RigSync::observe); `sync` must outlive the probe's use.
  explicit RigSyncProbe(rig::host::RigSync& sync, ExchangeSink on_exchange = nullptr);

  /// The monitor's probe: the worst reading (largest residual beyond its allowance) since the last
  /// call, or nothing when no checked exchange came back since then.
  [[nodiscard]] procedures::monitor::SyncProbe probe();

  [[nodiscard]] std::uint64_t exchanges() const { return state_->exchanges; }
  [[nodiscard]] std::optional<procedures::monitor::SyncReading> latest() const { return state_->latest; }

 private:
  static constexpr std::size_t kFastest = 8;
  struct State {
    std::optional<rig::SyncEstimate> prediction;  ///< the estimate after the previous exchange
    std::vector<Duration> fastest;                ///< the kFastest shortest round trips, ascending
    std::optional<procedures::monitor::SyncReading> latest;
    std::optional<procedures::monitor::SyncReading> worst_since_probe;
    std::uint64_t exchanges = 0;
  };
  std::shared_ptr<State> state_ = std::make_shared<State>();
};

/// The offset sample of one exchange, rig - host: T2 - (T1 + half the link round trip).
Duration exchange_offset(const rig::SyncExchange& x);

}  // namespace timerig::procedures::live_adapters
