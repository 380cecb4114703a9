#pragma once
// Matching camera frames to the trigger pulses that exposed them. A triggered camera numbers its
// frames; a frame lost in transport leaves a gap in the numbers, a trigger the camera ignored
// (it came during readout) leaves none. So the match follows the frame numbers from an anchor and
// checks every step against the one thing that cannot lie: a frame arrives after its trigger and
// within `max_latency` of it. A step that fails the check is re-anchored on arrival time alone.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/time/timestamp.hpp"

namespace timerig::procedures::trigger_sync {

struct TriggerFired {
  std::uint32_t id = 0;
  HostTime fired;           ///< canonical time of the trigger edge
  Duration uncertainty{0};  ///< one sigma of `fired`
  /// False when the device's fired report never came (lost on its link): the trigger still fired,
  /// so it still explains a frame, but `fired` is only the requested time and no fit may use it.
  bool reported = true;
};

struct TriggeredFrame {
  std::uint64_t frame_id = 0;
  CameraTime exposure_start;                ///< the camera's embedded stamp of the exposure start
  std::optional<CameraTime> trigger_latch;  ///< the camera's stamp of the trigger-line edge, if it reports one
  HostTime arrival;                         ///< host time the frame was received
};

struct MatchOptions {
  Duration max_latency = milliseconds(40);  ///< trigger -> frame arrival, at most
  /// Frame ids wrap at this modulus (0: they never wrap); GigE Vision block ids skip 0 on wrap.
  std::uint64_t id_modulus = 0;
  bool id_skips_zero = false;
};

struct FrameMatch {
  std::size_t trigger = 0;  ///< index into the trigger list
  std::size_t frame = 0;    ///< index into the frame list
};

struct MatchResult {
  std::vector<FrameMatch> matches;
  std::size_t triggers_without_frame = 0;  ///< dropped frames (or triggers the camera ignored)
  std::size_t frames_without_trigger = 0;
  std::size_t resyncs = 0;  ///< steps where the frame numbers disagreed with arrival times
};

/// Triggers in firing order, frames in arrival order.
MatchResult match_frames(const std::vector<TriggerFired>& triggers, const std::vector<TriggeredFrame>& frames,
                         const MatchOptions& options);

/// Frame-number steps from `from` to `to` under the wrap rule (1 for consecutive frames).
std::uint64_t id_step(std::uint64_t from, std::uint64_t to, const MatchOptions& options);

}  // namespace timerig::procedures::trigger_sync
