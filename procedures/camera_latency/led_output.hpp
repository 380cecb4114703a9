#pragma once
// The bench's LED for this procedure: `led: {driver: mock, ...}` straight on a world line, or
// `led: {driver: rig, channel: N}`: the rig is opened from the bench's `rig:` section, its clock
// sync started and awaited (pulses are scheduled in canonical time through the sync estimate), and
// the returned output owns the rig connection for as long as the procedure runs.

#include <memory>

#include "drivers/output/pulse_output.hpp"
#include "session/session.hpp"

namespace timerig::procedures::camera_latency {

std::unique_ptr<drivers::PulseOutput> open_led(Session& session);

}  // namespace timerig::procedures::camera_latency
