// Registers the rig drivers of this module with the rig factory. This file is linked as an object
// (not from a static archive) so that its registration always runs.
//
//   rig: {driver: qemu, firmware: PATH, qemu: BINARY}
//     firmware   the QEMU firmware image (build/firmware-stm32f4/timerig_fw_qemu.elf)
//     qemu       the emulator binary (default qemu-system-arm from PATH)
//   rig: {driver: serial, path: /dev/ttyUSB0, baud: 460800}
//     the board over a USB-UART bridge or CDC-ACM (the STM32F4 board build talks 460800 baud)

#include "core/config/bench.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/host/rig_section_keys.hpp"
#include "rig/qemu/qemu_link.hpp"
#include "rig/host/serial_link.hpp"

namespace timerig::rig::host {
namespace {

std::unique_ptr<Link> open_qemu_link(const config::DeviceConfig& section, Runtime& runtime) {
  section.node.expect_keys(rig_section_keys({"driver", "firmware", "qemu"}));
  QemuOptions options;
  options.firmware = resolve_firmware_path(section.node, section.node.string("firmware"));
  options.qemu = section.node.string_or("qemu", options.qemu);
  return std::make_unique<QemuLink>(options, runtime.clock());
}

std::unique_ptr<Link> open_serial_link(const config::DeviceConfig& section, Runtime& runtime) {
  section.node.expect_keys(rig_section_keys({"driver", "path", "baud"}));
  const auto baud = static_cast<std::uint32_t>(section.node.integer_or("baud", 460'800, config::Range::positive()));
  return std::make_unique<SerialLink>(section.node.string("path"), baud, runtime.clock());
}

const bool registered = [] {
  register_rig_link_driver("qemu", open_qemu_link);
  register_rig_link_driver("serial", open_serial_link);
  return true;
}();

}  // namespace
}  // namespace timerig::rig::host
