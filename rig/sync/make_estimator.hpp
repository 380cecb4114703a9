#pragma once
// Builds a clock-sync estimator by name: "robust" (the one the rig uses), "lowpass" and "px4" (the
// baselines it is benchmarked against) and "min-rtt" (a plain fastest-quarter regression the PPS
// truth check can judge), each with its default configuration. A new estimator is one file pair
// here and one line in make_estimator.cpp.

#include <array>
#include <memory>
#include <string_view>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

inline constexpr std::array<std::string_view, 4> kEstimatorKinds{"robust", "lowpass", "px4", "min-rtt"};

/// Throws BadInput naming the known kinds when `kind` is none of them.
std::unique_ptr<ClockSyncEstimator> make_clock_sync_estimator(std::string_view kind);

}  // namespace timerig::rig
