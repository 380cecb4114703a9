#pragma once
// The rig-link capability's backends by name (rig/rig_links.cpp lists them, one line each): how
// the host reaches the bench's rig. Each backend checks its own keys of the `rig:` section; every
// section also takes the keys of rig_section_keys.hpp (lead_time_ms, converge_us).
//
//   rig: {driver: sim, serial: ..., mock: {...}}       the simulated rig (rig/sim/sim_rig_config.hpp)
//   rig: {driver: hid, path: /dev/hidraw3}             or {driver: hid, vid: 0x1209, pid: 0x7452}
//   rig: {driver: usb, vid: 0x1209, pid: 0x7453}       USB bulk (libusb)
//   rig: {driver: serial, path: /dev/ttyUSB0, baud: 460800}   the board over a USB-UART bridge
//   rig: {driver: qemu, firmware: PATH, qemu: BINARY}  the firmware running in QEMU

#include <memory>
#include <optional>
#include <string>

#include "core/config/backend_registry.hpp"
#include "core/runtime/runtime.hpp"
#include "rig/host/link.hpp"
#include "rig/host/rig_ground_truth.hpp"

namespace timerig::rig::host {

/// A rig link as a backend opened it.
struct RigLink {
  /// What the link reaches into (the simulated rig itself), kept until after the link is gone.
  std::shared_ptr<void> owner;
  std::unique_ptr<Link> link;
  /// The simulated rig's truth, or null on hardware.
  RigGroundTruth* truth = nullptr;
  /// Say hello at once; a rig that powers up later is greeted when it announces itself.
  bool greet_now = true;
};

using RigLinkRegistry = config::BackendRegistry<RigLink, Runtime>;
using RigLinkBackend = RigLinkRegistry::Entry;

/// Every rig-link backend (rig/rig_links.cpp).
const RigLinkRegistry& rig_link_registry();

RigLinkBackend hid_rig_link_backend();
RigLinkBackend usb_rig_link_backend();
RigLinkBackend serial_rig_link_backend();
RigLinkBackend sim_rig_link_backend();   // rig/sim
RigLinkBackend qemu_rig_link_backend();  // rig/qemu

}  // namespace timerig::rig::host
