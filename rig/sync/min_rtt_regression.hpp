#pragma once
// A plain ping-pong estimator: keep the last `window` exchanges, fit a line (offset against host
// time) through the fastest quarter of them by RTT. Queueing only ever adds delay, so the fastest
// exchanges are the ones whose offset sample is least biased (the chrony/phc2sys -N idea). It does
// nothing about link asymmetry, which is exactly what the PPS truth check measures.

#include <deque>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

class MinRttRegression final : public ClockSyncEstimator {
 public:
  explicit MinRttRegression(std::size_t window = 120, double keep_fraction = 0.25, Duration rtt_gate = milliseconds(10))
      : window_(window), keep_fraction_(keep_fraction), rtt_gate_(rtt_gate) {}
  [[nodiscard]] std::string_view name() const override { return "min-rtt"; }
  bool add(const SyncExchange& exchange) override;
  [[nodiscard]] SyncEstimate estimate(HostTime at) const override;
  void reset() override { exchanges_.clear(); }

 private:
  std::size_t window_;
  double keep_fraction_;
  Duration rtt_gate_;
  std::deque<SyncExchange> exchanges_;
};

}  // namespace timerig::rig
