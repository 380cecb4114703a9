// The CAN-bus backends, one line each.

#include "drivers/can/can_bus_registry.hpp"

namespace timerig::can {

const CanBusRegistry& can_bus_registry() {
  static const CanBusRegistry registry("CAN bus", {
                                                      socketcan_bus_backend(),
                                                      mock_can_bus_backend(),
                                                  });
  return registry;
}

}  // namespace timerig::can
