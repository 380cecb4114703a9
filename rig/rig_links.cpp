// The rig-link backends, one line each, and the check of a bench's `rig:` section.

#include "rig/host/rig_device.hpp"
#include "rig/host/rig_link_registry.hpp"

namespace timerig::rig::host {

const RigLinkRegistry& rig_link_registry() {
  static const RigLinkRegistry registry("rig link", {
                                                        sim_rig_link_backend(),
                                                        hid_rig_link_backend(),
                                                        usb_rig_link_backend(),
                                                        serial_rig_link_backend(),
                                                        qemu_rig_link_backend(),
                                                    });
  return registry;
}

RigSpec parse_rig(const config::Bench& bench) {
  const config::DeviceConfig& section = bench.device("rig");
  RigSpec spec;
  spec.driver = section.driver;
  spec.settings.lead_time = from_milliseconds(section.node.number_or("lead_time_ms", 100.0, config::Range::positive()));
  if (section.node.has("converge_us")) {
    spec.settings.converge = from_microseconds(section.node.number("converge_us", config::Range::positive()));
  }
  spec.open_link = rig_link_registry().parse(section, bench);
  return spec;
}

std::unique_ptr<RigDevice> open_rig(const config::Bench& bench, Runtime& runtime,
                                    std::unique_ptr<ClockSyncEstimator> estimator) {
  return open_rig(parse_rig(bench), runtime, std::move(estimator));
}

std::unique_ptr<RigDevice> open_synced_rig(const config::Bench& bench, Runtime& runtime,
                                           std::unique_ptr<ClockSyncEstimator> estimator, SyncStart start) {
  auto device = open_rig(bench, runtime, std::move(estimator));
  await_sync(*device, runtime, start);
  return device;
}

}  // namespace timerig::rig::host
