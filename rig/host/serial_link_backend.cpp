// `rig: {driver: serial, path: /dev/ttyUSB0, baud: 460800}`: the board over a USB-UART bridge or
// CDC-ACM (the STM32F4 board build talks 460800 baud).

#include "rig/host/rig_link_registry.hpp"
#include "rig/host/rig_section_keys.hpp"
#include "rig/host/serial_link.hpp"

namespace timerig::rig::host {

RigLinkBackend serial_rig_link_backend() {
  return {"serial", [](const config::DeviceConfig& section, const config::Bench&) -> RigLinkRegistry::Opener {
            section.node.expect_keys(rig_section_keys({"driver", "path", "baud"}));
            const auto baud =
                static_cast<std::uint32_t>(section.node.integer_or("baud", 460'800, config::Range::positive()));
            const std::string path = section.node.string("path");
            return [path, baud](Runtime& runtime) {
              return RigLink{{}, std::make_unique<SerialLink>(path, baud, runtime.clock())};
            };
          }};
}

}  // namespace timerig::rig::host
