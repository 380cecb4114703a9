#include "procedures/trigger_sync/aravis_acquisition.hpp"

#include <algorithm>
#include <vector>

#include "core/errors.hpp"
#include "procedures/trigger_sync/aravis_triggered_stream.hpp"
#include "procedures/trigger_sync/trigger_line.hpp"

namespace timerig::trigger_sync {

namespace {

/// How long the camera is watched, started and not yet triggered, for frames it should not send.
Duration untriggered_window(const TriggerSyncOptions& options) {
  return std::max(2 * options.match.max_latency, milliseconds(250));
}

/// The host fires each trigger by writing the camera's TriggerSoftware register. Every frame the
/// stream delivers is kept: one a trigger did not cause must show as unmatched, not be skipped.
void acquire_software(Runtime& runtime, TriggeredStream& stream, const TriggerSyncOptions& options, Acquisition& a) {
  const Duration period = from_seconds(1.0 / options.rate_hz);
  stream.start();
  a.untriggered_frames = 0;
  for (const HostTime quiet_until = runtime.now() + untriggered_window(options); runtime.now() < quiet_until;) {
    if (stream.pop(quiet_until - runtime.now(), runtime)) {
      ++*a.untriggered_frames;
    }
  }
  // Waits up to `first` for a frame, then takes whatever else is already queued.
  const auto take_frames = [&](Duration first) {
    for (auto frame = stream.pop(first, runtime); frame; frame = stream.pop(Duration::zero(), runtime)) {
      a.frames.push_back(*frame);
    }
  };
  HostTime next = runtime.now() + milliseconds(20);
  for (std::size_t k = 0; k < options.triggers && !runtime.stop_requested(); ++k) {
    runtime.wait_until(next);
    next += period;
    const HostTime before = runtime.now();
    stream.software_trigger();
    const HostTime after = runtime.now();
    a.triggers.push_back({static_cast<std::uint32_t>(k + 1), before + (after - before) / 2, (after - before) / 2});
    // Waits for this trigger's frame at most until the next trigger is due; a later one comes
    // with the next trigger's.
    take_frames(std::min(options.match.max_latency, std::max(Duration::zero(), next - runtime.now())));
  }
  take_frames(options.match.max_latency);  // the last trigger's frame, if late
  stream.stop();
}

/// The bench's trigger line (a rig output or a host GPIO) drives the camera's trigger input;
/// frames are popped by a runtime pump as they arrive.
void acquire_on_line(Runtime& runtime, const config::Bench& bench, TriggeredStream& stream,
                     const TriggerSyncOptions& options, Acquisition& a) {
  auto* real = dynamic_cast<RealRuntime*>(&runtime);
  if (real == nullptr) {
    throw BadInput(bench.file() + ": an Aravis camera needs a bench with real devices");
  }
  TriggerLine line(bench, runtime);
  a.backend += ":" + line.name();
  line.name_rig_in(a);
  std::vector<TriggeredFrame> arrived;
  const auto pump = real->add_pump([&](Duration max_wait) {
    if (auto frame = stream.pop(max_wait, runtime)) {
      arrived.push_back(*frame);
    }
  });
  stream.start();
  runtime.wait_for(untriggered_window(options));
  a.untriggered_frames = arrived.size();
  arrived.clear();
  line.fire(options, a.triggers, [&] {
    a.frames.insert(a.frames.end(), arrived.begin(), arrived.end());
    arrived.clear();
  });
  stream.stop();
}

}  // namespace

void acquire_aravis(Runtime& runtime, const config::Bench& bench, const TriggerSyncOptions& options, Acquisition& a) {
  const auto& camera = bench.device("camera");
  camera.node.expect_keys({"driver", "model", "device", "trigger", "exposure_us"});
  const auto trigger = camera.node.choice_or("trigger", {"software", "line0", "line1", "line2", "line3"}, "software");
  const std::string source = trigger == "software" ? "Software" : "Line" + trigger.substr(4);
  a.camera_model = camera.node.string_or("model", camera.node.string("device"));
  a.backend = "aravis:" + camera.node.string("device") + ":" + trigger;
  TriggeredStream stream(camera, source);
  if (trigger == "software") {
    acquire_software(runtime, stream, options, a);
  } else {
    acquire_on_line(runtime, bench, stream, options, a);
  }
}

Acquisition acquire_aravis(Runtime& runtime, const config::Bench& bench, const TriggerSyncOptions& options) {
  Acquisition a;
  acquire_aravis(runtime, bench, options, a);
  return a;
}

}  // namespace timerig::trigger_sync
