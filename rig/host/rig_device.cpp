#include "rig/host/rig_device.hpp"

#include <algorithm>
#include <mutex>
#include <utility>

#include <fmt/format.h>

#include "rig/sim/sim_rig.hpp"
#include "rig/host/hid_link.hpp"
#include "rig/host/rig_pulse_output.hpp"
#include "rig/host/rig_section_keys.hpp"
#include "rig/host/usb_link.hpp"

namespace timerig::rig::host {

namespace {

std::map<std::string, LinkOpener>& registry() {
  static std::map<std::string, LinkOpener> drivers = {
      {"hid", [](const config::DeviceConfig& section, Runtime& runtime) { return open_hid_link(section, runtime); }},
      {"usb", [](const config::DeviceConfig& section, Runtime& runtime) { return open_usb_link(section, runtime); }},
      // "qemu" and "serial" are registered by the modules that implement them.
  };
  return drivers;
}

}  // namespace

void register_rig_link_driver(const std::string& driver, LinkOpener opener) { registry()[driver] = std::move(opener); }

std::vector<std::string> rig_link_drivers() {
  std::vector<std::string> names = {"sim"};
  for (const auto& [name, opener] : registry()) {
    names.push_back(name);
  }
  return names;
}

RigDevice::RigDevice(std::unique_ptr<Link> link, Runtime& runtime, std::unique_ptr<ClockSyncEstimator> estimator,
                     std::string driver, Duration lead_time)
    : link_(std::move(link)), driver_(std::move(driver)), lead_time_(lead_time) {
  if (auto* real = dynamic_cast<RealRuntime*>(&runtime)) {
    pump_ = real->add_pump([link = link_.get()](Duration max_wait) { link->poll(max_wait); });
  }
  client_ = std::make_unique<RigClient>(*link_, runtime);
  sync_ = std::make_unique<RigSync>(*client_, std::move(estimator));
}

void RigDevice::ensure_connected() const {
  if (!link_->is_open()) {
    throw DeviceError(link_->name() + ": link lost: " + link_->lost_reason(), /*lost=*/true);
  }
}

RigDevice::~RigDevice() {
  pump_.reset();
  sync_.reset();
  client_.reset();
  link_.reset();
}

std::unique_ptr<drivers::PulseOutput> RigDevice::pulse_output(std::uint8_t channel, std::string name) {
  if (client_->identified() && channel >= client_->identity().output_channels) {
    throw BadInput(fmt::format("rig {} has {} output channels; channel {} does not exist", client_->identity().serial,
                               client_->identity().output_channels, channel));
  }
  return std::make_unique<RigPulseOutput>(*this, channel, std::move(name));
}

namespace {
/// Sorts what the client received into per-channel queues and hands out one channel's.
template <class Item>
std::vector<Item> take_channel(std::vector<Item> fresh, std::map<std::uint8_t, std::vector<Item>>& by_channel,
                               std::uint8_t channel) {
  for (auto& item : fresh) {
    by_channel[item.channel].push_back(std::move(item));
  }
  return std::exchange(by_channel[channel], {});
}
}  // namespace

std::vector<RigPulseReport> RigDevice::take_pulses(std::uint8_t channel) {
  return take_channel(client_->take_pulses(), pulses_by_channel_, channel);
}

std::vector<RigEdge> RigDevice::take_edges(std::uint8_t channel) {
  return take_channel(client_->take_edges(), edges_by_channel_, channel);
}

std::unique_ptr<RigDevice> open_rig(const config::Bench& bench, Runtime& runtime,
                                    std::unique_ptr<ClockSyncEstimator> estimator) {
  const config::DeviceConfig& section = bench.device("rig");
  const Duration lead = from_milliseconds(section.node.number_or("lead_time_ms", 100.0, config::Range::positive()));
  if (section.node.has("converge_us")) {
    estimator->set_convergence_threshold(
        from_microseconds(section.node.number("converge_us", config::Range::positive())));
  }
  if (section.driver == "sim") {
    sim::SimWorld* world = runtime.world();
    if (world == nullptr) {
      section.node.fail("driver", "a driver of real hardware: the sim rig needs a simulated bench");
    }
    auto params = sim_port::SimRigParams::parse(section.node, kAnyDriverRigKeys);
    const bool boots_now = params.boot_at_s <= runtime.now().seconds() + 1e-3;
    auto rig = std::make_shared<sim_port::SimRig>(*world, std::move(params));
    auto device = std::make_unique<RigDevice>(rig->make_link(), runtime, std::move(estimator), "sim", lead);
    device->set_sim_rig(rig);
    // A rig that boots later than now is greeted when it announces itself.
    if (boots_now) {
      device->client().hello();
    }
    return device;
  }
  const auto it = registry().find(section.driver);
  if (it == registry().end()) {
    std::string known;
    for (const auto& name : rig_link_drivers()) {
      known += (known.empty() ? "" : ", ") + name;
    }
    section.node.fail("driver", "one of " + known);
  }
  auto device =
      std::make_unique<RigDevice>(it->second(section, runtime), runtime, std::move(estimator), section.driver, lead);
  device->client().hello();
  return device;
}

std::unique_ptr<RigDevice> open_synced_rig(const config::Bench& bench, Runtime& runtime,
                                           std::unique_ptr<ClockSyncEstimator> estimator, const std::string& who,
                                           SyncStart start) {
  auto device = open_rig(bench, runtime, std::move(estimator));
  device->sync().set_acquisition_rate(kAcquisitionRateHz);
  device->sync().start(start.rate_hz, start.burst);
  const HostTime deadline = runtime.now() + start.converge_within;
  while (!device->sync().estimate(runtime.now()).converged) {
    device->ensure_connected();
    if (runtime.stop_requested()) {
      throw DeviceError(who + ": stopped while waiting for the rig's clock sync to converge");
    }
    if (runtime.now() >= deadline) {
      throw DeviceError(fmt::format("{}: the rig's clock sync did not converge within {:.0f} s", who,
                                    to_seconds(start.converge_within)));
    }
    runtime.wait_for(milliseconds(250));
  }
  return device;
}

}  // namespace timerig::rig::host
