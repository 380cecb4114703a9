// `can: {driver: socketcan, interface: can0, send_timeout_ms: 10}`: a kernel CAN interface, read while the runtime
// waits.

#include "drivers/can/can_bus_registry.hpp"
#include "drivers/can/socketcan/socketcan_bus.hpp"

namespace timerig::can {

CanBusBackend socketcan_bus_backend() {
  return {"socketcan", [](const config::DeviceConfig& section, const config::Bench&) -> CanBusRegistry::Opener {
            (void)parse_can_settings(section, {"mock", "send_timeout_ms"});
            const SocketCanOptions options = parse_socketcan_options(section.node);
            return [section, options](drivers::DeviceContext& context) {
              Runtime& runtime = context.runtime();
              if (runtime.world() != nullptr) {
                section.node.fail("driver", "mock on a simulated bench (socketcan needs real devices)");
              }
              auto bus = std::make_unique<SocketCanBus>(options, runtime.clock());
              auto pump = runtime.add_pump([raw = bus.get()](Duration max_wait) { raw->pump(max_wait); });
              return drivers::Opened<CanBus>{std::move(bus), std::move(pump)};
            };
          }};
}

}  // namespace timerig::can
