#pragma once
// A drivers::PulseOutput on one output channel of the rig: a pulse requested at canonical time t is
// scheduled at the rig time the sync estimate maps t to, and its fired report (the edge the rig's
// timer achieved) comes back converted to canonical time with the estimate's uncertainty.

#include <cstdint>
#include <string>
#include <vector>

#include "drivers/output/pulse_output.hpp"
#include "rig/host/rig_device.hpp"

namespace timerig::rig::host {

class RigPulseOutput final : public drivers::PulseOutput {
 public:
  RigPulseOutput(RigDevice& rig, std::uint8_t channel, std::string name);

  [[nodiscard]] std::string name() const override { return name_; }
  /// Throws DeviceError when the clock has no estimate yet.
  std::uint32_t schedule(HostTime at, Duration width) override;
  std::vector<drivers::FiredPulse> take_fired() override;
  [[nodiscard]] Duration lead_time() const override { return rig_.lead_time(); }

 private:
  RigDevice& rig_;
  std::uint8_t channel_;
  std::string name_;
};

}  // namespace timerig::rig::host
