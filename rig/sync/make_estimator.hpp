#pragma once
// Builds a clock-sync estimator by name: "robust" (the one the rig uses), "lowpass" and "px4" (the
// baselines it is benchmarked against), each with its default configuration.

#include <array>
#include <memory>
#include <string_view>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

inline constexpr std::array<std::string_view, 3> kEstimatorKinds{"robust", "lowpass", "px4"};

/// Throws BadInput naming the known kinds when `kind` is none of them.
std::unique_ptr<ClockSyncEstimator> make_clock_sync_estimator(std::string_view kind);

}  // namespace timerig::rig
