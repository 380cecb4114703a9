#include "rig/host/rig_pulse_output.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace timerig::rig::host {

RigPulseOutput::RigPulseOutput(RigDevice& rig, std::uint8_t channel, std::string name)
    : rig_(rig), channel_(channel), name_(std::move(name)) {
  if (name_.empty()) {
    name_ = fmt::format("rig.out{}", channel_);
  }
}

std::uint32_t RigPulseOutput::schedule(HostTime at, Duration width) {
  const SyncEstimate estimate = rig_.sync().estimate(rig_.client().runtime().now());
  if (estimate.empty) {
    throw DeviceError(name_ + ": cannot schedule a pulse before the rig clock has been synchronised");
  }
  // Worth sending again until the pulse's own time: a late request still fires (reported late).
  return rig_.client().schedule_pulse(channel_, estimate.model.convert(at), width, protocol::Polarity::active_high, at);
}

std::vector<drivers::FiredPulse> RigPulseOutput::take_fired() {
  std::vector<drivers::FiredPulse> out;
  for (const auto& report : rig_.take_pulses(channel_)) {
    if (report.cancelled) {
      spdlog::warn("{}: pulse {} was cancelled by the rig (reset or counter load)", name_, report.pulse_id);
      continue;
    }
    // The newest estimate, evaluated where the pulse fired: it has seen the exchanges around it.
    const SyncEstimate now = rig_.sync().estimate(report.arrival);
    const HostTime fired = now.model.invert(report.fired);
    const SyncEstimate at_fire = rig_.sync().estimate(fired);
    // The sync error is the same for every pulse near this one: all of it is shared.
    out.push_back(drivers::FiredPulse{report.pulse_id, fired, at_fire.uncertainty, report.width, report.late,
                                      at_fire.uncertainty});
  }
  return out;
}

}  // namespace timerig::rig::host
