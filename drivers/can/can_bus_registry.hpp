#pragma once
// The CAN-bus capability's backends by name (can_bus_backends.cpp lists them, one line each) and
// the keys every `can:` section takes:
//
//   can: {driver: mock | socketcan, interface: can0, node_id: 127, bitrate: 1000000}
//
// A mock bus carries the simulated ESCs of the airframe on the bench (their truth in each motor's
// `mock:` block), which is why a bus is opened once the session knows its airframe.

#include <cstdint>
#include <string>

#include "core/config/backend_registry.hpp"
#include "drivers/can/can_bus.hpp"
#include "drivers/device_context.hpp"

namespace timerig::can {

/// The settings every `can:` section carries.
struct CanSettings {
  std::string interface = "can0";
  std::uint8_t node_id = 127;  ///< the host's own DroneCAN node id
  double bitrate = 1e6;
};

/// Reads the keys every `can:` section takes (checking the section holds no others besides `extra`).
CanSettings parse_can_settings(const config::DeviceConfig& section, std::initializer_list<std::string_view> extra = {});

using CanBusRegistry = config::BackendRegistry<drivers::Opened<CanBus>, drivers::DeviceContext>;
using CanBusBackend = CanBusRegistry::Entry;

/// Every CAN-bus backend (can_bus_backends.cpp).
const CanBusRegistry& can_bus_registry();

CanBusBackend mock_can_bus_backend();
CanBusBackend socketcan_bus_backend();

}  // namespace timerig::can
