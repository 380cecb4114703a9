// `pps: {driver: rfc2783, device: /dev/pps0, edges: assert|clear|both, assert_is_rising: true}`:
// the kernel's PPS stamps through the RFC 2783 API, polled while the runtime waits, each converted
// from CLOCK_REALTIME with the offset read around its own fetch.

#include <algorithm>

#include "drivers/edges/edge_input_registry.hpp"
#include "drivers/edges/rfc2783/rfc2783_source.hpp"

namespace timerig::drivers {

EdgeInputBackend rfc2783_edge_input_backend() {
  return {"rfc2783", [](const config::DeviceConfig& section, const config::Bench&) -> EdgeInputRegistry::Opener {
            const auto& node = section.node;
            auto keys = edge_section_keys();
            keys.insert(keys.end(), {"device", "edges", "assert_is_rising"});
            node.expect_keys(keys);
            (void)edge_rig_channel(section);
            (void)edge_declared_latency(section);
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
              auto source = std::make_unique<Rfc2783Source>(path, std::make_unique<TimeppsApi>(path), o,
                                                            std::make_unique<SystemRealtimeClock>(runtime.clock()));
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
