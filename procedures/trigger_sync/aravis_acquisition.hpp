#pragma once
// Trigger-sync acquisition through Aravis: `camera: {driver: aravis, device: ..., trigger: T}`.
// T = software: the host fires the trigger by a register write (the host clock is read on either
// side of it, the midpoint is the fired time, half the span its uncertainty).
// T = line0..line3: the camera's FrameStart follows the rising edge of that input, which the
// bench's `trigger:` line drives (a rig output through its clock sync, or a host GPIO line).
// Frames are stamped with their receipt (Aravis' system timestamp of the leader packet, on the
// canonical clock). Before the first trigger the started camera is watched for a quarter second:
// frames it sends then are `untriggered_frames`, a camera free-running despite its trigger mode
// (Aravis' in-process "Fake" camera does; its fake GigE Vision camera on loopback, which CI
// serves, obeys). No trigger latch is read, so the delay stays folded into the offset.

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"

namespace timerig::trigger_sync {

/// Fills `acquisition` as frames and triggers come: a device lost mid-run leaves what came before.
void acquire_aravis(Runtime& runtime, const config::Bench& bench, const TriggerSyncOptions& options,
                    Acquisition& acquisition);
Acquisition acquire_aravis(Runtime& runtime, const config::Bench& bench, const TriggerSyncOptions& options);

}  // namespace timerig::trigger_sync
