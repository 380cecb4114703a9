#pragma once
// The camera's hardware trigger line, whoever drives it: a rig output channel (the precise path:
// the rig's timer places each edge and reports where it put it, through the rig's clock sync) or a
// host GPIO line through libgpiod (the fallback when no rig channel is free: each edge is stamped
// with the host clock read right after the line was set). The bench says which:
//   trigger: {driver: rig, channel: 1}
//   trigger: {driver: gpiod, chip: gpiochip0, line: 17, set_latency_us: 50}
// The camera side (which of its inputs, which edge) is the camera's own configuration.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/output/pulse_output.hpp"
#include "procedures/trigger_sync/frame_matching.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"

namespace timerig::drivers {
class GpiodOutputLine;
class HostPulseOutput;
}  // namespace timerig::drivers
namespace timerig::rig::host {
class RigDevice;
}  // namespace timerig::rig::host

namespace timerig::trigger_sync {

class TriggerLine {
 public:
  /// Opens the bench's `trigger:` line; a rig is opened and its clock sync run until converged.
  TriggerLine(const config::Bench& bench, Runtime& runtime);
  ~TriggerLine();
  TriggerLine(const TriggerLine&) = delete;
  TriggerLine& operator=(const TriggerLine&) = delete;

  /// Fires `options.triggers` pulses at `options.rate_hz`, each requested a lead time ahead (with
  /// the newest clock model at the time of the request), into `triggers` in id order; calls
  /// `collect` between waits so that the caller takes its frames as they come. A trigger whose
  /// fired report was lost on the link is kept, at its requested time, for matching only. When
  /// the device is lost mid-run, `triggers` holds what was fired up to then and the error goes on.
  void fire(const TriggerSyncOptions& options, std::vector<TriggerFired>& triggers,
            const std::function<void()>& collect);

  [[nodiscard]] std::string name() const { return output_->name(); }
  /// Names the rig that fired the triggers in the acquisition (nothing for a host GPIO line).
  void name_rig_in(Acquisition& acquisition) const;

 private:
  Runtime& runtime_;
  std::unique_ptr<rig::host::RigDevice> rig_;
  std::unique_ptr<drivers::GpiodOutputLine> gpio_;
  std::unique_ptr<drivers::HostPulseOutput> host_output_;
  std::unique_ptr<drivers::PulseOutput> rig_output_;
  drivers::PulseOutput* output_ = nullptr;  // whichever of the two
  RealRuntime::PumpRegistration pump_;      // a host line's edges, driven while the runtime waits
};

}  // namespace timerig::trigger_sync
