#pragma once
// The acquisition of trigger-sync on any camera with a trigger input (FrameSource): the bench's
// camera set to its trigger input, watched for frames it sends unasked, then triggered at known
// times while every frame it delivers is kept.
//
// The trigger input is the camera section's `trigger:` (software, line0..line3); a section that
// leaves it at free_run means line0 on a bench with a `trigger:` output, the software trigger
// otherwise. A software trigger is the host writing the camera's trigger register: the fired time
// is the midpoint of that write, half its span the uncertainty. A line trigger is the bench's
// `trigger:` output (rig, gpiod or mock), fired a lead time ahead.
//
// Before the first trigger the started camera is watched for a quarter second: frames it sends
// then are `untriggered_frames`, a camera free-running despite its trigger mode (Aravis'
// in-process "Fake" camera does; its fake GigE Vision camera obeys). A frame's host time is the
// backend's stamp of it on the canonical clock (for Aravis its receipt: the leader packet's), else
// its arrival, so that a frame taken a trigger late does not look a trigger late.

#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "session/session.hpp"

namespace timerig::procedures::trigger_sync {

/// Fills `acquisition` as frames and triggers come: a device lost mid-run leaves what came before.
/// BadInput for a camera without the trigger input the bench asks for.
void acquire(Session& session, const TriggerSyncOptions& options, Acquisition& acquisition);

}  // namespace timerig::procedures::trigger_sync
