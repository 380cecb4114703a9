#include "procedures/trigger_sync/frame_matching.hpp"

#include <algorithm>

namespace timerig::procedures::trigger_sync {

std::uint64_t id_step(std::uint64_t from, std::uint64_t to, const MatchOptions& options) {
  if (options.id_modulus == 0) {
    return to - from;
  }
  std::uint64_t step = (to + options.id_modulus - from) % options.id_modulus;
  if (options.id_skips_zero && to < from) {
    step -= 1;  // 65535 -> 1 is one step: the id 0 is never used
  }
  return step;
}

namespace {
/// Whether `f` came after `t`, within the trigger's own uncertainty: a software trigger's frame
/// can be received before the register write returned, i.e. before the midpoint of that write.
bool could_follow(const TriggerFired& t, const TriggeredFrame& f) { return t.fired - t.uncertainty <= f.arrival; }

/// Whether `t` can have caused `f`: after it, and not later than the longest plausible latency.
bool plausible(const TriggerFired& t, const TriggeredFrame& f, const MatchOptions& o) {
  return could_follow(t, f) && f.arrival - t.fired <= o.max_latency;
}

/// The latest trigger (at or after `from`) that could have produced `frame`.
std::optional<std::size_t> anchor(const std::vector<TriggerFired>& triggers, std::size_t from,
                                  const TriggeredFrame& frame, const MatchOptions& o) {
  std::optional<std::size_t> best;
  for (std::size_t i = from; i < triggers.size() && could_follow(triggers[i], frame); ++i) {
    if (plausible(triggers[i], frame, o)) {
      best = i;
    }
  }
  return best;
}
}  // namespace

MatchResult match_frames(const std::vector<TriggerFired>& triggers, const std::vector<TriggeredFrame>& frames,
                         const MatchOptions& options) {
  MatchResult out;
  std::optional<FrameMatch> last;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::optional<std::size_t> t;
    if (last) {
      const std::uint64_t step = id_step(frames[last->frame].frame_id, frames[f].frame_id, options);
      const std::size_t candidate = last->trigger + static_cast<std::size_t>(step);
      if (step >= 1 && candidate < triggers.size() && plausible(triggers[candidate], frames[f], options)) {
        t = candidate;
      } else {
        ++out.resyncs;
        t = anchor(triggers, last->trigger + 1, frames[f], options);
      }
    } else {
      t = anchor(triggers, 0, frames[f], options);
    }
    if (!t) {
      ++out.frames_without_trigger;
      continue;
    }
    last = FrameMatch{*t, f};
    out.matches.push_back(*last);
  }
  // Triggers inside the matched span that no frame claimed: dropped frames.
  if (!out.matches.empty()) {
    const std::size_t span = out.matches.back().trigger - out.matches.front().trigger + 1;
    out.triggers_without_frame = span - out.matches.size();
    out.triggers_without_frame += out.matches.front().trigger;  // leading triggers never seen
  } else {
    out.triggers_without_frame = triggers.size();
  }
  return out;
}

}  // namespace timerig::procedures::trigger_sync
