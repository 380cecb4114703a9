#include "rig/sync/make_estimator.hpp"

#include <string>

#include "core/errors.hpp"
#include "rig/sync/lowpass_estimator.hpp"
#include "rig/sync/min_rtt_regression.hpp"
#include "rig/sync/px4_estimator.hpp"
#include "rig/sync/robust_estimator.hpp"

namespace timerig::rig {

std::unique_ptr<ClockSyncEstimator> make_clock_sync_estimator(std::string_view kind) {
  if (kind == "robust") {
    return std::make_unique<RobustEstimator>();
  }
  if (kind == "lowpass") {
    return std::make_unique<LowPassEstimator>();
  }
  if (kind == "px4") {
    return std::make_unique<Px4Estimator>();
  }
  if (kind == "min-rtt") {
    return std::make_unique<MinRttRegression>();
  }
  std::string known;
  for (const auto k : kEstimatorKinds) {
    known += (known.empty() ? "" : ", ") + std::string(k);
  }
  throw BadInput("unknown clock-sync estimator \"" + std::string(kind) + "\", expected one of: " + known);
}

}  // namespace timerig::rig
