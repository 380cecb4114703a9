#include "procedures/camera_latency/led_output.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/led/led_factory.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sync/make_estimator.hpp"

namespace timerig::procedures::camera_latency {

namespace {
/// A rig output together with the rig it belongs to; clock sync keeps running while it lives.
class RigLed final : public drivers::PulseOutput {
 public:
  RigLed(std::unique_ptr<rig::host::RigDevice> rig, std::uint8_t channel)
      : rig_(std::move(rig)), output_(rig_->pulse_output(channel, fmt::format("rig:out{}", channel))) {}
  ~RigLed() override { rig_->sync().stop(); }
  [[nodiscard]] std::string name() const override { return output_->name(); }
  std::uint32_t schedule(HostTime at, Duration width) override { return output_->schedule(at, width); }
  std::vector<drivers::FiredPulse> take_fired() override { return output_->take_fired(); }
  [[nodiscard]] Duration lead_time() const override { return output_->lead_time(); }

 private:
  std::unique_ptr<rig::host::RigDevice> rig_;
  std::unique_ptr<drivers::PulseOutput> output_;
};
}  // namespace

std::unique_ptr<drivers::PulseOutput> open_led(Session& session) {
  const auto& led = session.bench().device("led");
  if (led.driver != "rig") {
    return drivers::make_led_output(led, session.runtime());
  }
  led.node.expect_keys({"driver", "channel"});
  const auto channel = static_cast<std::uint8_t>(led.node.integer("channel", config::Range::between(0, 63)));
  auto device = rig::host::open_synced_rig(session.bench(), session.runtime(), rig::make_clock_sync_estimator("robust"),
                                           "camera-latency", {2.0, 4});
  return std::make_unique<RigLed>(std::move(device), channel);
}

}  // namespace timerig::procedures::camera_latency
