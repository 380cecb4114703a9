// `pps: {driver: rfc2783, device: /dev/pps0, edges: assert|clear|both, assert_is_rising: true}`:
// the kernel's PPS stamps through the RFC 2783 API, polled while the runtime waits.

#include <algorithm>

#include "drivers/edges/edge_input_registry.hpp"
#include "drivers/edges/rfc2783/rfc2783_source.hpp"

namespace timerig::drivers {

EdgeInputBackend rfc2783_edge_input_backend() {
  return {"rfc2783", [](const config::DeviceConfig& section, const config::Bench&) -> EdgeInputRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys({"driver", "device", "edges", "assert_is_rising", "rig_channel"});
            (void)edge_rig_channel(section);
            Rfc2783Options o;
            const auto edges = node.choice_or("edges", {"assert", "clear", "both"}, "assert");
            o.capture_assert = edges != "clear";
            o.capture_clear = edges != "assert";
            o.assert_is_rising = node.boolean_or("assert_is_rising", true);
            const auto path = node.string("device");
            return [section, o, path](DeviceContext& context) mutable {
              Runtime& runtime = context.runtime();
              if (runtime.world() != nullptr) {
                section.node.fail("driver", "mock on a simulated bench (rfc2783 needs real devices)");
              }
              o.realtime_minus_monotonic = measure_realtime_minus_monotonic();
              auto source = std::make_unique<Rfc2783Source>(path, std::make_unique<TimeppsApi>(path), o);
              auto pump = runtime.add_pump(
                  [raw = source.get()](Duration max_wait) { raw->poll(std::min(max_wait, milliseconds(200))); });
              auto input = std::make_unique<EdgeInput>();
              input->edges = std::move(source);
              input->model = "rfc2783";
              input->unit = path;
              return Opened<EdgeInput>{std::move(input), std::move(pump)};
            };
          }};
}

}  // namespace timerig::drivers
