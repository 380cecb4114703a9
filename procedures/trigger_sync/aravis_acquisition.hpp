#pragma once
// Trigger-sync acquisition through Aravis: `camera: {driver: aravis, device: Fake_1, trigger: software}`.
// The host fires the trigger (software trigger: the host clock is read on either side of the
// register write, the midpoint is the fired time, half the span its uncertainty), frames are popped
// from the stream and stamped on arrival. Aravis' in-process fake camera ("Fake" interface, device
// Fake_1) serves this in CI. No trigger latch is read, so the delay stays folded into the offset.

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"

namespace timerig::trigger_sync {

Acquisition acquire_aravis(Runtime& runtime, const config::DeviceConfig& camera, const TriggerSyncOptions& options);

}  // namespace timerig::trigger_sync
