#include "rig/host/rig_device.hpp"

#include <algorithm>
#include <utility>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "rig/host/rig_pulse_output.hpp"

namespace timerig::rig::host {

RigDevice::RigDevice(RigLink link, Runtime& runtime, std::unique_ptr<ClockSyncEstimator> estimator, std::string driver,
                     Duration lead_time)
    : link_(std::move(link)), driver_(std::move(driver)), lead_time_(lead_time) {
  pump_ = runtime.add_pump([link = link_.link.get()](Duration max_wait) { link->poll(max_wait); });
  client_ = std::make_unique<RigClient>(*link_.link, runtime);
  sync_ = std::make_unique<RigSync>(*client_, std::move(estimator));
}

void RigDevice::ensure_connected() const {
  if (!link_.link->is_open()) {
    throw DeviceError(link_.link->name() + ": link lost: " + link_.link->lost_reason(), /*lost=*/true);
  }
}

RigDevice::~RigDevice() {
  pump_.reset();
  sync_.reset();
  client_.reset();
  link_.link.reset();  // before what it reaches into (link_.owner)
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

std::unique_ptr<RigDevice> open_rig(const RigSpec& spec, Runtime& runtime,
                                    std::unique_ptr<ClockSyncEstimator> estimator) {
  if (spec.settings.converge) {
    estimator->set_convergence_threshold(*spec.settings.converge);
  }
  RigLink link = spec.open_link(runtime);
  const bool greet = link.greet_now;
  auto device =
      std::make_unique<RigDevice>(std::move(link), runtime, std::move(estimator), spec.driver, spec.settings.lead_time);
  if (greet) {
    device->client().hello();
  }
  return device;
}

void await_sync(RigDevice& rig, Runtime& runtime, SyncStart start) {
  if (!rig.sync().running()) {
    rig.sync().set_acquisition_rate(kAcquisitionRateHz);
    rig.sync().start(start.rate_hz, start.burst);
  }
  const HostTime deadline = runtime.now() + start.converge_within;
  while (!rig.sync().estimate(runtime.now()).converged) {
    rig.ensure_connected();
    if (runtime.stop_requested()) {
      throw Interrupted("stopped while waiting for the rig's clock sync to converge");
    }
    if (runtime.now() >= deadline) {
      throw DeviceError(
          fmt::format("the rig's clock sync did not converge within {:.0f} s", to_seconds(start.converge_within)));
    }
    runtime.wait_for(milliseconds(250));
  }
}

}  // namespace timerig::rig::host
