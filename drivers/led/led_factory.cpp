#include "drivers/led/led_factory.hpp"

#include <map>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/sim/wiring.hpp"
#include "drivers/led/mock_pulse_output.hpp"

namespace timerig::drivers {

namespace {
std::map<std::string, PulseOutputBuilder>& registry() {
  static std::map<std::string, PulseOutputBuilder> builders;
  return builders;
}
}  // namespace

void register_pulse_output_driver(const std::string& driver, PulseOutputBuilder builder) {
  registry()[driver] = std::move(builder);
}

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
      throw BadInput(fmt::format("{}:{}: led.driver: mock needs a fully simulated bench", led.node.file(),
                                 led.node.line()));
    }
    return std::make_unique<MockPulseOutput>(*runtime.world(), kMockLedLine, from_microseconds(jitter_us));
  }
  const auto it = registry().find(led.driver);
  if (it == registry().end()) {
    throw BadInput(fmt::format("{}:{}: led.driver: got \"{}\", expected mock{}", led.node.file(), led.node.line(),
                               led.driver, led.driver == "rig" ? " (the rig backend is not built into this binary)" : " or rig"));
  }
  return it->second(led, runtime);
}

}  // namespace timerig::drivers
