#include "procedures/trigger_sync/camera_acquisition.hpp"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "procedures/trigger_sync/trigger_line.hpp"

namespace timerig::procedures::trigger_sync {

namespace {

using drivers::camera::FrameSource;
using drivers::camera::TriggerInput;
using drivers::camera::TriggerSource;

/// How long the camera is watched, started and not yet triggered, for frames it should not send.
Duration untriggered_window(const TriggerSyncOptions& options) {
  return std::max(2 * options.match.max_latency, milliseconds(250));
}

/// The frames the camera delivered since the last call, as the matcher sees them. A frame the
/// backend delivered with data missing is a frame lost in transport.
void take_frames(FrameSource& camera, std::vector<TriggeredFrame>& into) {
  for (const auto& f : camera.take_frames()) {
    if (f.incomplete) {
      continue;
    }
    into.push_back({f.id, f.camera_stamp.value_or(CameraTime{}), f.trigger_latch, f.driver_stamp.value_or(f.arrival)});
  }
}

/// The trigger input the bench asks for, checked against what the camera has.
TriggerInput trigger_input(Session& session, FrameSource& camera) {
  const auto& section = session.bench().device("camera");
  const auto sources = camera.trigger_sources();
  if (sources.empty()) {
    section.node.fail("driver", fmt::format("a camera with a trigger input ({}); a {} camera has none",
                                            fmt::join(Session::cameras_with_trigger_input(), ", "), section.driver));
  }
  const TriggerInput input = session.camera_settings().trigger.value_or(
      TriggerInput{session.bench().has("trigger") ? TriggerSource::line0 : TriggerSource::software});
  if (std::find(sources.begin(), sources.end(), input.source) == sources.end()) {
    std::vector<std::string> names;
    for (const auto s : sources) {
      names.push_back(drivers::camera::to_string(s));
    }
    section.node.fail("trigger", fmt::format("one of the inputs this camera has ({})", fmt::join(names, ", ")));
  }
  return input;
}

/// The host fires each trigger by writing the camera's trigger register. Every frame the camera
/// delivers is kept: one a trigger did not cause must show as unmatched, not be skipped.
void fire_software(Runtime& runtime, FrameSource& camera, const TriggerSyncOptions& options, Acquisition& a) {
  const Duration period = from_seconds(1.0 / options.rate_hz);
  HostTime next = runtime.now() + milliseconds(20);
  for (std::size_t k = 0; k < options.triggers && !runtime.stop_requested(); ++k) {
    runtime.wait_until(next);
    take_frames(camera, a.frames);
    next += period;
    const HostTime before = runtime.now();
    camera.software_trigger();
    const HostTime after = runtime.now();
    a.triggers.push_back({static_cast<std::uint32_t>(k + 1), before + (after - before) / 2, (after - before) / 2});
  }
  runtime.wait_for(options.match.max_latency);  // the last trigger's frame, if late
  take_frames(camera, a.frames);
}

}  // namespace

void acquire(Session& session, const TriggerSyncOptions& options, Acquisition& a) {
  auto& runtime = session.runtime();
  // A backend without a trigger input is refused before its camera is opened.
  const auto& section = session.bench().device("camera");
  const auto with_input = Session::cameras_with_trigger_input();
  if (std::find(with_input.begin(), with_input.end(), section.driver) == with_input.end()) {
    section.node.fail("driver", fmt::format("a camera with a trigger input ({}); a {} camera has none",
                                            fmt::join(with_input, ", "), section.driver));
  }
  FrameSource& camera = session.camera();
  a.camera_model = camera.model();
  const TriggerInput input = trigger_input(session, camera);
  camera.set_trigger_input(input);
  a.backend = camera.name() + ":" + drivers::camera::to_string(input.source);
  drivers::PulseOutput* line = nullptr;
  if (input.source != TriggerSource::software) {
    line = &session.trigger();  // a rig output: the rig is opened and synced here, before the camera starts
    a.backend += ":" + line->name();
  }
  if (auto* rig = session.opened_rig()) {
    a.rig_serial = rig->client().identity().serial;
    a.rig_firmware = rig->client().identity().firmware;
    a.rig_link = rig->link().provenance();
  }
  camera.start();
  runtime.wait_for(untriggered_window(options));
  std::vector<TriggeredFrame> unasked;
  take_frames(camera, unasked);
  a.untriggered_frames = unasked.size();
  try {
    if (line == nullptr) {
      fire_software(runtime, camera, options, a);
    } else {
      rig::host::RigDevice* rig = session.opened_rig();
      fire_triggers(
          runtime, *line, options, a.triggers, [&] { take_frames(camera, a.frames); },
          [&]() { return rig != nullptr ? rig->sync().estimate(runtime.now()).uncertainty : Duration{0}; });
    }
  } catch (const DeviceError&) {
    take_frames(camera, a.frames);
    camera.stop();
    throw;
  }
  camera.stop();
}

}  // namespace timerig::procedures::trigger_sync
