#pragma once
// Baseline (a): the plain filter a first implementation reaches for. Each exchange yields an offset
// sample and an
// exponential low pass follows it. No drift term (so it lags a drifting clock by
// drift * period * (1 - gain) / gain), no spike rejection, no step detection.
// Its uncertainty is the low-passed RMS of the innovations; converged after a fixed count.

#include <cstddef>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

struct LowPassConfig {
  double gain = 0.1;                  ///< weight of each new sample
  std::size_t converge_samples = 30;  ///< three time constants at the default gain
};

class LowPassEstimator final : public ClockSyncEstimator {
 public:
  explicit LowPassEstimator(LowPassConfig config = {}) : config_(config) {}

  [[nodiscard]] std::string_view name() const override { return "lowpass"; }
  bool add(const SyncExchange& exchange) override;
  [[nodiscard]] SyncEstimate estimate(HostTime at) const override;
  void reset() override;

 private:
  LowPassConfig config_;
  std::size_t count_ = 0;
  double offset_ns_ = 0;
  double innovation_var_ = 0;
};

}  // namespace timerig::rig
