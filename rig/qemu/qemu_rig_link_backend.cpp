// `rig: {driver: qemu, firmware: PATH, qemu: BINARY}`: the rig's firmware running in QEMU.
//     firmware   the QEMU firmware image (build/firmware-stm32f4/timerig_fw_qemu.elf)
//     qemu       the emulator binary (default qemu-system-arm from PATH)

#include "rig/host/rig_link_registry.hpp"
#include "rig/host/rig_section_keys.hpp"
#include "rig/qemu/qemu_link.hpp"

namespace timerig::rig::host {

RigLinkBackend qemu_rig_link_backend() {
  return {"qemu", [](const config::DeviceConfig& section, const config::Bench&) -> RigLinkRegistry::Opener {
            section.node.expect_keys(rig_section_keys({"driver", "firmware", "qemu"}));
            QemuOptions options;
            options.firmware = resolve_firmware_path(section.node, section.node.string("firmware"));
            options.qemu = section.node.string_or("qemu", options.qemu);
            return [options](Runtime& runtime) {
              return RigLink{{}, std::make_unique<QemuLink>(options, runtime.clock())};
            };
          }};
}

}  // namespace timerig::rig::host
