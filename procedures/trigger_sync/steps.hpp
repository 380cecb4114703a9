#pragma once
// The steps of `timerig trigger-sync` after the acquisition (camera_acquisition.hpp): analyse
// (frames matched to triggers, the camera clock fitted, each frame's trigger delay) and record
// (measurements, results, the camera model's calibration, plots).

#include <optional>
#include <vector>

#include "core/record/record.hpp"
#include "procedures/trigger_sync/camera_clock_fit.hpp"
#include "procedures/trigger_sync/frame_matching.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "session/session.hpp"

namespace timerig::procedures::trigger_sync {

struct Analysis {
  MatchResult matching;
  std::optional<CameraClockFit> fit;
  std::vector<double> delays_ns;    ///< trigger latch -> exposure start of each matched frame
  std::vector<std::size_t> fitted;  ///< trigger index of each fitted pair
  bool has_latch = false;
};

/// The phases "match" and "fit" (into `rec`). `acquired`: whether the acquisition ran to its end
/// (a lost device ends it early).
Analysis analyse(record::Record& rec, Session& session, const Acquisition& a, const TriggerSyncOptions& options,
                 bool acquired);
/// Measurements, results, calibration and plots.
void write_record(record::Record& rec, const Acquisition& a, const Analysis& analysis);

}  // namespace timerig::procedures::trigger_sync
