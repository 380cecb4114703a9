#include "rig/qemu/qemu_link.hpp"

#include <filesystem>

#include "core/config/config_node.hpp"
#include "rig/firmware/ports/stm32f4/pin_map.hpp"

namespace timerig::rig::host {

QemuLink::QemuLink(QemuOptions options, const HostClock& clock)
    : machine_(std::make_unique<QemuMachine>(std::move(options), clock)), serial_(machine_->take_serial_link()) {
  serial_->on_receive([this](HostTime arrival, std::span<const std::uint8_t> bytes) { deliver(arrival, bytes); });
  serial_->on_lost([this](const std::string& why) {
    mark_lost(why + (machine_->running() ? "" : " (QEMU exited: " + machine_->output() + ")"));
  });
  // A qtest command waits for QEMU, and QEMU waits for its serial output to be read.
  machine_->while_waiting([this] { serial_->poll(Duration::zero()); });
}

QemuLink::~QemuLink() { close(); }

void QemuLink::set_input(std::uint8_t channel, bool level) {
  constexpr auto& inputs = stm32f4::pins::kInputs;
  if (channel >= sizeof inputs / sizeof inputs[0]) {
    throw BadInput("qemu: the rig has no input " + std::to_string(channel));
  }
  machine_->set_gpio_input(inputs[channel].number, level);  // GPIOA: SYSCFG GPIO input = pin number
}

void QemuLink::do_write(std::span<const std::uint8_t> bytes) { serial_->write(bytes); }
void QemuLink::do_poll(Duration max_wait) { serial_->poll(max_wait); }
void QemuLink::do_close() {
  serial_->close();
  machine_->stop();
}

std::string resolve_firmware_path(const config::ConfigNode& section, const std::string& path) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates = {fs::path(path)};
  if (fs::path(path).is_relative()) {
    candidates.push_back(fs::path(section.file()).parent_path() / path);
#if defined(TIMERIG_BUILD_DIR)
    candidates.push_back(fs::path(TIMERIG_BUILD_DIR) / path);
    candidates.push_back(fs::path(TIMERIG_BUILD_DIR) / fs::path(path).filename());
    candidates.push_back(fs::path(TIMERIG_BUILD_DIR) / "firmware-stm32f4" / fs::path(path).filename());
#endif
  }
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c)) return c.string();
  }
  section.fail("firmware",
               "a firmware image that exists (build it: cmake --build build; it lands in "
               "build/firmware-stm32f4/timerig_fw_qemu.elf)");
}

}  // namespace timerig::rig::host
