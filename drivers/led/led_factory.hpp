#pragma once
// Builds the bench's LED output from its `led:` section:
//   led: {driver: mock, mock: {jitter_us: 2}}   a MockPulseOutput on the world line kMockLedLine
// and names the world line the bench's LED lights (for `led: {driver: rig, channel: N}` the rig's
// output line sim::rig_output_line(N)), so a mock camera can look at it. The rig's own output is
// built with the rig (procedures/camera_latency/led_output.hpp), which owns the connection.

#include <memory>
#include <string>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/output/pulse_output.hpp"

namespace timerig::drivers {

inline const std::string kMockLedLine = "led.mock";

/// The mock LED output of a `led: {driver: mock}` section; BadInput (file:line:key) otherwise.
std::unique_ptr<PulseOutput> make_led_output(const config::DeviceConfig& led, Runtime& runtime);

/// The world line the bench's LED drives (empty when the LED is not simulated).
std::string led_world_line(const config::DeviceConfig& led);

}  // namespace timerig::drivers
