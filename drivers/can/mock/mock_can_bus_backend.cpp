// `can: {driver: mock, bitrate: 1000000}`: the simulated bus, with the airframe's simulated ESCs.

#include "core/sim/wiring.hpp"
#include "drivers/can/can_bus_registry.hpp"
#include "drivers/can/mock/mock_airframe_bus.hpp"
#include "drivers/can/mock/mock_motor_params.hpp"

namespace timerig::can {

namespace mock {

MockAirframeBus::MockAirframeBus(sim::SimWorld& world, double bitrate, const config::Airframe* airframe)
    : bus_(world, bitrate) {
  if (airframe == nullptr) {
    return;
  }
  const auto tacho_first = airframe->tacho_first_channel();
  for (std::size_t i = 0; i < airframe->motors().size(); ++i) {
    const auto& m = airframe->motors()[i];
    if (!m.mock) {
      m.node.fail("mock", "a mock: block with the motor's ground truth (the bench's CAN bus is simulated)");
    }
    MockEscOptions options{.blades = m.blades, .tacho_line = std::nullopt};
    if (tacho_first) {
      options.tacho_line = sim::rig_input_line(*tacho_first + static_cast<int>(i));
    }
    escs_.push_back(std::make_unique<MockEsc>(world, bus_, m, parse_mock_motor(*m.mock), options));
  }
}

}  // namespace mock

CanBusBackend mock_can_bus_backend() {
  return {"mock", [](const config::DeviceConfig& section, const config::Bench&) -> CanBusRegistry::Opener {
            const auto settings = parse_can_settings(section, {"mock"});
            return [section, settings](drivers::DeviceContext& context) {
              sim::SimWorld* world = context.runtime().world();
              if (world == nullptr) {
                section.node.fail("driver", "a simulated bench (every device mock/sim) for the mock CAN bus");
              }
              return drivers::Opened<CanBus>{
                  std::make_unique<mock::MockAirframeBus>(*world, settings.bitrate, context.airframe()), {}};
            };
          }};
}

}  // namespace timerig::can
