#pragma once
// `timerig trigger-sync`: the bench's camera is triggered at known times (its trigger input driven
// by the bench's `trigger:` output, or its software trigger), on any camera backend that has a
// trigger input; frames are matched to triggers (sequence-aware, tolerant of drops); the camera's
// embedded clock is fitted to canonical time (offset + drift, residuals and outliers); the trigger
// -> exposure-start delay and its jitter are measured from the camera's own latch of the trigger
// edge where it reports one.

#include <optional>
#include <string>
#include <vector>

#include "core/record/record.hpp"
#include "procedures/trigger_sync/frame_matching.hpp"
#include "session/session.hpp"

namespace timerig::procedures::trigger_sync {

struct TriggerSyncOptions {
  std::size_t triggers = 600;
  double rate_hz = 20.0;
  Duration width = milliseconds(1);
  MatchOptions match;
};

/// What one acquisition produced, whatever the camera backend.
struct Acquisition {
  std::string camera_model;
  std::string backend;
  std::vector<TriggerFired> triggers;
  std::vector<TriggeredFrame> frames;
  /// Frames that came while the camera waited, before the first trigger: a camera that ignores its
  /// trigger mode (free-running) delivers them, and then no frame can be trusted to be a trigger's.
  std::optional<std::size_t> untriggered_frames;
  std::string rig_serial;  ///< the rig that fired the triggers (empty for a host-triggered camera)
  std::string rig_firmware;
  nlohmann::json rig_link = nlohmann::json::object();  ///< the rig link's timing settings
};

/// Matches, fits and measures an acquisition into a record (exposed for backends tested apart).
record::Record analyse_trigger_sync(Session& session, const Acquisition& acquisition, const TriggerSyncOptions& options,
                                    const std::string& started_utc);

record::Record run(Session& session, const TriggerSyncOptions& options);

}  // namespace timerig::procedures::trigger_sync
