#pragma once
// Firing the camera's hardware trigger line, whoever drives it: the bench's `trigger:` output (a
// rig output channel: the precise path, the rig's timer places each edge and reports where it put
// it through the rig's clock sync; or a host GPIO line, each edge stamped with the host clock read
// right after the line was set; or a mock wire). Which of the camera's inputs it is wired to is the
// camera's own setting.

#include <functional>
#include <vector>

#include "core/runtime/runtime.hpp"
#include "drivers/output/pulse_output.hpp"
#include "procedures/trigger_sync/frame_matching.hpp"

namespace timerig::procedures::trigger_sync {

struct TriggerSyncOptions;

/// Fires `options.triggers` pulses at `options.rate_hz` on `output`, each requested a lead time
/// ahead (with the newest clock model at the time of the request), into `triggers` in id order;
/// calls `collect` between waits so that the caller takes its frames as they come. A trigger whose
/// fired report was lost on the link is kept, at its requested time with `unreported_sigma()` as its
/// uncertainty, for matching only. When a device is lost mid-run, `triggers` holds what was fired up
/// to then and the error goes on.
void fire_triggers(Runtime& runtime, drivers::PulseOutput& output, const TriggerSyncOptions& options,
                   std::vector<TriggerFired>& triggers, const std::function<void()>& collect,
                   const std::function<Duration()>& unreported_sigma);

}  // namespace timerig::procedures::trigger_sync
