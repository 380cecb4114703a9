// `pps: {driver: mock, rig_channel: N, mock: {...}}`: a simulated GPS receiver driving the PPS wire
// (and the rig input it is wired to), stamped on the host by a simulated kernel PPS interrupt.

#include <cmath>

#include "core/sim/wiring.hpp"
#include "drivers/edges/edge_input_registry.hpp"
#include "drivers/edges/mock/mock_gps.hpp"
#include "drivers/edges/mock/sim_edge_source.hpp"

namespace timerig::drivers {

EdgeInputBackend mock_pps_backend() {
  return {"mock", [](const config::DeviceConfig& section, const config::Bench&) -> EdgeInputRegistry::Opener {
            const auto params = MockGpsParams::parse(section.node);
            (void)edge_declared_latency(section);
            return [section, params](DeviceContext& context) {
              sim::SimWorld* world = context.runtime().world();
              if (world == nullptr) {
                section.node.fail("driver", "rfc2783 or gpiod (the mock GPS needs a simulated bench)");
              }
              auto input = std::make_unique<EdgeInput>();
              input->edges =
                  std::make_unique<SimEdgeSource>(*world, sim::kGpsPpsLine, "host-pps (mock)",
                                                  SimStamping{.latency = Duration{std::llround(params.host_latency_ns)},
                                                              .jitter = Duration{std::llround(params.host_jitter_ns)}});
              auto gps = std::make_unique<MockGps>(*world, params);
              gps->keep_running();
              input->receiver = std::move(gps);
              input->model = "mock-gps";
              input->unit = "gps.pps";
              return Opened<EdgeInput>{std::move(input), {}};
            };
          }};
}

}  // namespace timerig::drivers
