// `{driver: rig, channel: N}`: the rig's output channel N. The rig's timer places each edge and
// reports where it put it; requests and reports go through the rig's clock sync, which the session
// runs (once, for every device on the rig) until it has converged.

#include <fmt/format.h>

#include "drivers/output/pulse_output_registry.hpp"

namespace timerig::drivers {

PulseOutputBackend rig_pulse_output_backend() {
  return {"rig", [](const config::DeviceConfig& section, const config::Bench& bench) -> PulseOutputRegistry::Opener {
            section.node.expect_keys({"driver", "channel"});
            const auto channel =
                static_cast<std::uint8_t>(section.node.integer("channel", config::Range::between(0, 63)));
            if (!bench.has("rig")) {
              section.node.fail("driver",
                                "an output the bench has: `driver: rig` drives a rig output, and the bench has "
                                "no `rig:` section");
            }
            return [channel](DeviceContext& context) {
              return Opened<PulseOutput>{
                  context.rig_channels().pulse_output(channel, fmt::format("rig:out{}", channel)), {}};
            };
          }};
}

}  // namespace timerig::drivers
