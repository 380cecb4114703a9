#pragma once
// Builds the bench's LED output from its `led:` section:
//   led: {driver: mock, mock: {jitter_us: 2}}   a MockPulseOutput on the world line kMockLedLine
//   led: {driver: rig, channel: N}              the rig's output N (sim::rig_output_line(N)), built by
//                                               the builder the rig host driver registers under "rig"
// and names the world line the LED lights, so a mock camera can look at it.

#include <functional>
#include <memory>
#include <string>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/output/pulse_output.hpp"

namespace timerig::drivers {

inline const std::string kMockLedLine = "led.mock";

using PulseOutputBuilder = std::function<std::unique_ptr<PulseOutput>(const config::DeviceConfig&, Runtime&)>;

/// Lets a module that owns a pulse-output backend (the rig host driver) make it available by name.
void register_pulse_output_driver(const std::string& driver, PulseOutputBuilder builder);

/// The LED output the bench describes; BadInput (file:line:key) for an unknown or malformed section.
std::unique_ptr<PulseOutput> make_led_output(const config::DeviceConfig& led, Runtime& runtime);

/// The world line the bench's LED drives (empty when the LED is not simulated).
std::string led_world_line(const config::DeviceConfig& led);

}  // namespace timerig::drivers
