#include "drivers/led/led_factory.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/sim/wiring.hpp"
#include "drivers/output/mock/mock_pulse_output.hpp"

namespace timerig::drivers {

std::string led_world_line(const config::DeviceConfig& led) {
  if (led.driver == "mock") {
    return kMockLedLine;
  }
  if (led.driver == "rig") {
    return sim::rig_output_line(static_cast<int>(led.node.integer("channel", config::Range::between(0, 63))));
  }
  return {};
}

std::unique_ptr<PulseOutput> make_led_output(const config::DeviceConfig& led, Runtime& runtime) {
  if (led.driver == "mock") {
    led.node.expect_keys({"driver", "mock"});
    double jitter_us = 0.0;
    if (const auto mock = led.mock()) {
      mock->expect_map();
      mock->expect_keys({"jitter_us"});
      jitter_us = mock->number_or("jitter_us", 0.0, config::Range::non_negative());
    }
    if (runtime.world() == nullptr) {
      throw BadInput(
          fmt::format("{}:{}: led.driver: mock needs a fully simulated bench", led.node.file(), led.node.line()));
    }
    return std::make_unique<MockPulseOutput>(*runtime.world(), kMockLedLine, from_microseconds(jitter_us));
  }
  throw BadInput(fmt::format("{}:{}: led.driver: got \"{}\", expected mock (a rig output is opened with the rig)",
                             led.node.file(), led.node.line(), led.driver));
}

}  // namespace timerig::drivers
