// `{driver: gpiod, chip: gpiochip0, line: 17, set_latency_us: 50}`: pulses on a host GPIO line
// (libgpiod v1), each stamped with the host clock read right after the line was set, so only as
// punctual as the host's scheduling: the fallback where no rig channel is free.

#include <algorithm>
#include <chrono>
#include <exception>
#include <thread>

#include "drivers/gpio/gpiod_line_output.hpp"
#include "drivers/output/pulse_output_registry.hpp"

namespace timerig::drivers {

namespace {
/// The line and the output driving it, as one device.
class GpiodPulseOutput final : public PulseOutput {
 public:
  GpiodPulseOutput(const std::string& chip, unsigned offset, const std::string& consumer, const HostClock& clock,
                   Duration sigma)
      : line_(chip, offset, /*initial_high=*/false, consumer), output_(line_, clock, sigma) {}
  GpiodPulseOutput(const GpiodPulseOutput&) = delete;
  GpiodPulseOutput& operator=(const GpiodPulseOutput&) = delete;
  /// A run that ends (or is stopped) mid-pulse leaves the line low: pulses still pending never fire.
  ~GpiodPulseOutput() override {
    try {
      line_.set(false);
    } catch (const std::exception&) {
      // A line that cannot be set any more is released below either way.
    }
  }
  [[nodiscard]] std::string name() const override { return output_.name(); }
  std::uint32_t schedule(HostTime at, Duration width) override { return output_.schedule(at, width); }
  std::vector<FiredPulse> take_fired() override { return output_.take_fired(); }
  [[nodiscard]] Duration lead_time() const override { return output_.lead_time(); }
  HostPulseOutput& output() { return output_; }

 private:
  GpiodOutputLine line_;
  HostPulseOutput output_;
};
}  // namespace

PulseOutputBackend gpiod_pulse_output_backend() {
  return {"gpiod", [](const config::DeviceConfig& section, const config::Bench&) -> PulseOutputRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys({"driver", "chip", "line", "set_latency_us"});
            const std::string chip = node.string("chip");
            const auto offset = static_cast<unsigned>(node.integer("line", config::Range::between(0, 4095)));
            const auto sigma = from_microseconds(node.number_or("set_latency_us", 50.0, config::Range::positive()));
            return [section, chip, offset, sigma](DeviceContext& context) {
              Runtime& runtime = context.runtime();
              if (runtime.world() != nullptr) {
                section.node.fail("driver", "rig or mock on a simulated bench (a gpiod line needs real devices)");
              }
              auto device =
                  std::make_unique<GpiodPulseOutput>(chip, offset, "timerig-" + section.kind, runtime.clock(), sigma);
              // The line moves only when the host gets to it: service it whenever its next edge is
              // due, sleeping in between rather than spinning.
              auto pump = runtime.add_pump([out = &device->output(), &runtime](Duration max_wait) {
                const auto next = out->service();
                const HostTime now = runtime.clock().now();
                const HostTime until = next ? std::min(*next, now + max_wait) : now + max_wait;
                if (now < until) {
                  std::this_thread::sleep_for(std::chrono::nanoseconds((until - now).count()));
                  out->service();
                }
              });
              return Opened<PulseOutput>{std::move(device), std::move(pump)};
            };
          }};
}

}  // namespace timerig::drivers
