#pragma once
// What a simulated rig knows and no estimator may see: its true clock. The sim rig's link backend
// hands it to the RigDevice beside the link, so that tests and the sync procedure's truth columns
// can judge an estimate against it; a rig on hardware has none.

#include "core/time/timestamp.hpp"

namespace timerig::rig::host {

class RigGroundTruth {
 public:
  virtual ~RigGroundTruth() = default;
  /// Whether the rig is powered and its counter running (a rig that is off has no clock to be true to).
  [[nodiscard]] virtual bool running() const = 0;
  /// Rig time - canonical host time at host time t, in ns (meaningful while running()).
  [[nodiscard]] virtual double offset_ns(HostTime t) = 0;
  /// The rig oscillator's true frequency error at host time t, in ppm.
  [[nodiscard]] virtual double rate_ppm(HostTime t) = 0;
};

}  // namespace timerig::rig::host
