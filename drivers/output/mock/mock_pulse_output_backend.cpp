// `{driver: mock, mock: {jitter_us}}`: a pulse straight onto the wire "<kind>.mock" of the simulated
// world (an LED on an untimed line, a camera trigger without a rig).

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/output/mock/mock_pulse_output.hpp"
#include "drivers/output/pulse_output_registry.hpp"
#include "drivers/output/pulse_wire.hpp"

namespace timerig::drivers {

PulseOutputBackend mock_pulse_output_backend() {
  return {"mock", [](const config::DeviceConfig& section, const config::Bench&) -> PulseOutputRegistry::Opener {
            section.node.expect_keys({"driver", "mock"});
            double jitter_us = 0.0;
            if (const auto mock = section.mock()) {
              mock->expect_map();
              mock->expect_keys({"jitter_us"});
              jitter_us = mock->number_or("jitter_us", 0.0, config::Range::non_negative());
            }
            return [section, jitter_us](DeviceContext& context) {
              sim::SimWorld* world = context.runtime().world();
              if (world == nullptr) {
                throw BadInput(fmt::format("{}:{}: {}.driver: mock needs a fully simulated bench", section.node.file(),
                                           section.node.line(), section.kind));
              }
              return Opened<PulseOutput>{
                  std::make_unique<MockPulseOutput>(*world, simulated_wire(section), from_microseconds(jitter_us)), {}};
            };
          }};
}

}  // namespace timerig::drivers
