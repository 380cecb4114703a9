#include "procedures/trigger_sync/trigger_line.hpp"

#include <algorithm>
#include <map>

#include "core/errors.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"

namespace timerig::procedures::trigger_sync {

void fire_triggers(Runtime& runtime, drivers::PulseOutput& output, const TriggerSyncOptions& options,
                   std::vector<TriggerFired>& triggers, const std::function<void()>& collect,
                   const std::function<Duration()>& unreported_sigma) {
  const Duration period = from_seconds(1.0 / options.rate_hz);
  const Duration lead = output.lead_time();
  const HostTime first = runtime.now() + lead + milliseconds(10);
  const HostTime end = first + period * static_cast<std::int64_t>(options.triggers) + options.match.max_latency;
  std::size_t requested = 0;
  std::map<std::uint32_t, HostTime> unreported;  // requested, fired report not back yet
  // A report lost on the rig's link (or never sent, the device gone) does not mean the trigger
  // did not fire: it stays, at the time it was asked for, for matching only.
  const auto keep_unreported = [&] {
    const Duration sigma = unreported_sigma ? unreported_sigma() : Duration{0};
    for (const auto& [id, at] : unreported) {
      triggers.push_back({id, at, sigma, false});
    }
    std::sort(triggers.begin(), triggers.end(), [](const auto& x, const auto& y) { return x.id < y.id; });
  };
  try {
    while (runtime.now() < end && !runtime.stop_requested()) {
      while (requested < options.triggers &&
             !(runtime.now() + lead * 2 < first + period * static_cast<std::int64_t>(requested))) {
        const HostTime at = first + period * static_cast<std::int64_t>(requested);
        unreported[output.schedule(at, options.width)] = at;
        ++requested;
      }
      // Wake for the next request in time: an output with a short lead (a host line: 1 ms) would
      // otherwise be handed several triggers at once, already late, after a long wait. (That
      // instant is in the future: everything due by now + 2 leads was requested above.)
      HostTime wake = std::min(end, runtime.now() + milliseconds(50));
      if (requested < options.triggers) {
        wake = std::min(wake, first + period * static_cast<std::int64_t>(requested) - lead * 2);
      }
      runtime.wait_until(wake);
      for (const auto& p : output.take_fired()) {
        triggers.push_back({p.id, p.fired, p.uncertainty, true});
        unreported.erase(p.id);
      }
      collect();
    }
  } catch (const DeviceError&) {
    collect();
    keep_unreported();
    throw;
  }
  keep_unreported();
}

}  // namespace timerig::procedures::trigger_sync
