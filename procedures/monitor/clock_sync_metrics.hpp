#pragma once
// The rig's clock sync as the monitor's metrics: the estimate's offset, one sigma and convergence,
// the exchange counters, and a bound on the offset's error that holds whatever the path asymmetry,
// kept over the exchanges as they come back (forgotten when the rig resets: they described a
// counter that no longer exists).

#include <memory>

#include "procedures/monitor/metrics_exporter.hpp"

namespace timerig::rig {
class SyncErrorBound;
}
namespace timerig::rig::host {
class RigDevice;
class RigSync;
}  // namespace timerig::rig::host

namespace timerig::procedures::monitor {

class ClockSyncMetricsSource {
 public:
  /// Observes `rig`'s exchanges and resets from now on; `rig` must outlive every call to at().
  explicit ClockSyncMetricsSource(rig::host::RigDevice& rig);

  /// The clock sync at host time `now`; error_bound_s once an estimate and an exchange exist.
  [[nodiscard]] ClockSyncMetrics at(HostTime now) const;

 private:
  const rig::host::RigSync& sync_;
  // Shared with the rig's observers, which may outlive this object.
  std::shared_ptr<rig::SyncErrorBound> bound_;
};

}  // namespace timerig::procedures::monitor
