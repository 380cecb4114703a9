#include "procedures/trigger_sync/trigger_line.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <thread>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "drivers/gpio/gpiod_line_output.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sync/make_estimator.hpp"

namespace timerig::trigger_sync {

TriggerLine::TriggerLine(const config::Bench& bench, Runtime& runtime) : runtime_(runtime) {
  const auto& trig = bench.device("trigger");
  const auto& node = trig.node;
  if (trig.driver == "rig") {
    node.expect_keys({"driver", "channel"});
    const auto channel = static_cast<std::uint8_t>(node.integer("channel", config::Range::between(0, 63)));
    if (!bench.has("rig")) {
      throw BadInput(bench.file() +
                     ": trigger: {driver: rig} fires the camera trigger from the rig; the bench has "
                     "no rig: section");
    }
    rig_ = rig::host::open_synced_rig(bench, runtime, rig::make_clock_sync_estimator("robust"), "trigger-sync");
    rig_output_ = rig_->pulse_output(channel, fmt::format("rig:out{}", channel));
    output_ = rig_output_.get();
    return;
  }
  if (trig.driver == "gpiod") {
    node.expect_keys({"driver", "chip", "line", "set_latency_us"});
    auto* real = dynamic_cast<RealRuntime*>(&runtime);
    if (real == nullptr) {
      node.fail("driver", "rig on a simulated bench (a gpiod line needs real devices)");
    }
    const auto offset = static_cast<unsigned>(node.integer("line", config::Range::between(0, 4095)));
    gpio_ = std::make_unique<drivers::GpiodOutputLine>(node.string("chip"), offset, /*initial_high=*/false,
                                                       "timerig-trigger");
    const auto sigma = from_microseconds(node.number_or("set_latency_us", 50.0, config::Range::positive()));
    host_output_ = std::make_unique<drivers::HostPulseOutput>(*gpio_, runtime.clock(), sigma);
    // The line moves only when the host gets to it: service it whenever its next edge is due,
    // sleeping in between rather than spinning.
    pump_ = real->add_pump([this](Duration max_wait) {
      const auto next = host_output_->service();
      const HostTime now = runtime_.clock().now();
      const HostTime until = next ? std::min(*next, now + max_wait) : now + max_wait;
      if (now < until) {
        std::this_thread::sleep_for(std::chrono::nanoseconds((until - now).count()));
        host_output_->service();
      }
    });
    output_ = host_output_.get();
    return;
  }
  node.fail("driver", "rig (a rig output channel) or gpiod (a host GPIO line)");
}

TriggerLine::~TriggerLine() {
  pump_.reset();
  rig_output_.reset();
  if (rig_) {
    rig_->sync().stop();
  }
}

void TriggerLine::name_rig_in(Acquisition& acquisition) const {
  if (rig_) {
    acquisition.rig_serial = rig_->client().identity().serial;
    acquisition.rig_firmware = rig_->client().identity().firmware;
    acquisition.rig_link = rig_->link().provenance();
  }
}

void TriggerLine::fire(const TriggerSyncOptions& options, std::vector<TriggerFired>& triggers,
                       const std::function<void()>& collect) {
  const Duration period = from_seconds(1.0 / options.rate_hz);
  const Duration lead = output_->lead_time();
  const HostTime first = runtime_.now() + lead + milliseconds(10);
  const HostTime end = first + period * static_cast<std::int64_t>(options.triggers) + options.match.max_latency;
  std::size_t requested = 0;
  std::map<std::uint32_t, HostTime> unreported;  // requested, fired report not back yet
  // A report lost on the rig's link (or never sent, the device gone) does not mean the trigger
  // did not fire: it stays, at the time it was asked for, for matching only.
  const auto keep_unreported = [&] {
    const Duration sigma = rig_ ? rig_->sync().estimate(runtime_.now()).uncertainty : Duration{0};
    for (const auto& [id, at] : unreported) {
      triggers.push_back({id, at, sigma, false});
    }
    std::sort(triggers.begin(), triggers.end(), [](const auto& x, const auto& y) { return x.id < y.id; });
  };
  try {
    while (runtime_.now() < end && !runtime_.stop_requested()) {
      while (requested < options.triggers &&
             !(runtime_.now() + lead * 2 < first + period * static_cast<std::int64_t>(requested))) {
        const HostTime at = first + period * static_cast<std::int64_t>(requested);
        unreported[output_->schedule(at, options.width)] = at;
        ++requested;
      }
      // Wake for the next request in time: an output with a short lead (a host line: 1 ms) would
      // otherwise be handed several triggers at once, already late, after a long wait. (That
      // instant is in the future: everything due by now + 2 leads was requested above.)
      HostTime wake = std::min(end, runtime_.now() + milliseconds(50));
      if (requested < options.triggers) {
        wake = std::min(wake, first + period * static_cast<std::int64_t>(requested) - lead * 2);
      }
      runtime_.wait_until(wake);
      for (const auto& p : output_->take_fired()) {
        triggers.push_back({p.id, p.fired, p.uncertainty, true});
        unreported.erase(p.id);
      }
      collect();
    }
  } catch (const DeviceError&) {
    collect();
    keep_unreported();
    throw;
  }
  keep_unreported();
}

}  // namespace timerig::trigger_sync
