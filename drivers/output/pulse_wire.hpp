#pragma once
// The wire of the simulated world that a bench's output section drives, so that a simulated device
// can be wired to it (a mock camera sees the LED's light and its trigger input): a mock output
// drives "<kind>.mock" ("led.mock", "trigger.mock"), a rig output the rig's output line. Outputs
// off the simulated world (a host GPIO line) drive none.

#include <string>

#include "core/config/bench.hpp"
#include "core/sim/wiring.hpp"

namespace timerig::drivers {

inline const std::string kMockLedLine = "led.mock";

/// The wire `output` drives, or empty.
inline std::string simulated_wire(const config::DeviceConfig& output) {
  if (output.driver == "mock") {
    return output.kind + ".mock";
  }
  if (output.driver == "rig") {
    return sim::rig_output_line(static_cast<int>(output.node.integer("channel", config::Range::between(0, 63))));
  }
  return {};
}

/// The wire the bench's `kind:` output drives, or empty (no such section, or not simulated).
inline std::string simulated_wire(const config::Bench& bench, const std::string& kind) {
  return bench.has(kind) ? simulated_wire(bench.device(kind)) : std::string{};
}

}  // namespace timerig::drivers
