#include "procedures/monitor/clock_sync_metrics.hpp"

#include "rig/host/rig_device.hpp"
#include "rig/host/rig_sync.hpp"
#include "rig/sync/error_bound.hpp"

namespace timerig::procedures::monitor {

ClockSyncMetricsSource::ClockSyncMetricsSource(rig::host::RigDevice& rig)
    : sync_(rig.sync()), bound_(std::make_shared<rig::SyncErrorBound>()) {
  bound_->set_timer_hz(rig.client().identity().timer_hz);
  rig.sync().observe([bound = bound_](const rig::SyncExchange& x, bool /*accepted*/) { bound->add(x); });
  rig.client().on_reset([bound = bound_](const rig::host::RigIdentity& id) {
    bound->clear();
    bound->set_timer_hz(id.timer_hz);
  });
}

ClockSyncMetrics ClockSyncMetricsSource::at(HostTime now) const {
  const auto estimate = sync_.estimate(now);
  ClockSyncMetrics m;
  if (!estimate.empty) {
    m.offset_s = to_seconds(estimate.model.offset_at(now));
    m.uncertainty_s = to_seconds(estimate.uncertainty);
    if (const auto bound = bound_->at(estimate, now)) {
      m.error_bound_s = to_seconds(*bound);
    }
  }
  m.converged = estimate.converged;
  m.exchanges_total = sync_.accepted() + sync_.rejected();
  m.rejected_total = sync_.rejected();
  m.resets_total = sync_.resets();
  return m;
}

}  // namespace timerig::procedures::monitor
