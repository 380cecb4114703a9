#pragma once
// The pulse-output capability's backends by name (pulse_output_backends.cpp lists them, one line
// each): what drives the bench's `led:` and `trigger:` lines.
//
//   {driver: rig, channel: N}                       the rig's output N, on its timer, through its clock sync
//   {driver: gpiod, chip: gpiochip0, line: 17, set_latency_us: 50}   a host GPIO line
//   {driver: mock, mock: {jitter_us: 2}}            a wire of the simulated world

#include "core/config/backend_registry.hpp"
#include "drivers/device_context.hpp"
#include "drivers/output/pulse_output.hpp"

namespace timerig::drivers {

using PulseOutputRegistry = config::BackendRegistry<Opened<PulseOutput>, DeviceContext>;
using PulseOutputBackend = PulseOutputRegistry::Entry;

/// Every pulse-output backend (pulse_output_backends.cpp).
const PulseOutputRegistry& pulse_output_registry();

PulseOutputBackend mock_pulse_output_backend();
PulseOutputBackend gpiod_pulse_output_backend();
PulseOutputBackend rig_pulse_output_backend();

}  // namespace timerig::drivers
