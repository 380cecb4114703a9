// The pulse-output backends, one line each.

#include "drivers/output/pulse_output_registry.hpp"

namespace timerig::drivers {

const PulseOutputRegistry& pulse_output_registry() {
  static const PulseOutputRegistry registry("pulse output", {
                                                                rig_pulse_output_backend(),
                                                                gpiod_pulse_output_backend(),
                                                                mock_pulse_output_backend(),
                                                            });
  return registry;
}

}  // namespace timerig::drivers
