#pragma once
// The rig as a session sees it, built from the bench's `rig:` section: the link (sim, hid, usb, or
// a driver registered by another module such as qemu/serial), the protocol client, background
// clock sync, and pulse outputs per channel for the LED and trigger devices
// (`led: {driver: rig, channel: N}`).
//
//   rig: {driver: sim, serial: ..., mock: {...}}       the simulated rig (sim_rig_config.hpp)
//   rig: {driver: hid, path: /dev/hidraw3}             or {driver: hid, vid: 0x1209, pid: 0x7452}
//   rig: {driver: usb, vid: 0x1209, pid: 0x7453}       USB bulk (libusb)
//
// Any driver also takes `lead_time_ms` (how far ahead pulses must be requested; default 100) and
// `converge_us` (the sync uncertainty at which the estimate counts as converged; default 15, the
// robust estimator's gate for a USB link; a UART bridge or QEMU needs milliseconds).

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/output/pulse_output.hpp"
#include "rig/host/link.hpp"
#include "rig/host/rig_client.hpp"
#include "rig/host/rig_sync.hpp"
#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig::sim_port {
class SimRig;
}

namespace timerig::rig::host {

/// Opens the link of one rig driver from its bench section. Keys of the section other than
/// `driver` and `lead_time_ms` are the driver's to check.
using LinkOpener = std::function<std::unique_ptr<Link>(const config::DeviceConfig& section, Runtime& runtime)>;

/// Adds a link driver by name (the QEMU and serial ports register theirs here).
void register_rig_link_driver(const std::string& driver, LinkOpener opener);
/// Driver names known to open_rig().
std::vector<std::string> rig_link_drivers();

class RigDevice {
 public:
  RigDevice(std::unique_ptr<Link> link, Runtime& runtime, std::unique_ptr<ClockSyncEstimator> estimator,
            std::string driver, Duration lead_time);
  ~RigDevice();
  RigDevice(const RigDevice&) = delete;
  RigDevice& operator=(const RigDevice&) = delete;

  [[nodiscard]] RigClient& client() { return *client_; }
  [[nodiscard]] RigSync& sync() { return *sync_; }
  [[nodiscard]] Link& link() { return *link_; }
  /// Throws a lost-device error (which procedures turn into a partial record) once the link is gone.
  void ensure_connected() const;
  [[nodiscard]] const std::string& driver() const { return driver_; }
  [[nodiscard]] Duration lead_time() const { return lead_time_; }

  /// A PulseOutput on output `channel`, scheduling in canonical time through the sync estimate.
  std::unique_ptr<drivers::PulseOutput> pulse_output(std::uint8_t channel, std::string name = {});
  /// Fired-pulse reports of one channel (the client's reports, sorted out per channel).
  std::vector<RigPulseReport> take_pulses(std::uint8_t channel);
  /// Captured edges of one input channel (the client's edges, sorted out per channel).
  std::vector<RigEdge> take_edges(std::uint8_t channel);

  /// The simulated rig behind the link (mock-only ground truth), or nullptr on hardware.
  [[nodiscard]] sim_port::SimRig* mock_sim_rig() { return sim_rig_.get(); }
  void set_sim_rig(std::shared_ptr<sim_port::SimRig> rig) { sim_rig_ = std::move(rig); }

 private:
  std::shared_ptr<sim_port::SimRig> sim_rig_;  // destroyed after the link that points into it
  std::unique_ptr<Link> link_;
  RealRuntime::PumpRegistration pump_;  // the real runtime polls the link while this device lives
  std::unique_ptr<RigClient> client_;
  std::unique_ptr<RigSync> sync_;
  std::string driver_;
  Duration lead_time_;
  std::map<std::uint8_t, std::vector<RigPulseReport>> pulses_by_channel_;
  std::map<std::uint8_t, std::vector<RigEdge>> edges_by_channel_;
};

/// Builds the rig of `bench` (its `rig:` section), says hello, and returns it ready for sync.
/// Throws BadInput for a bad section, DeviceError when the rig does not answer.
std::unique_ptr<RigDevice> open_rig(const config::Bench& bench, Runtime& runtime,
                                    std::unique_ptr<ClockSyncEstimator> estimator);

struct SyncStart {
  double rate_hz = 2.0;  ///< exchanges per second once converged (4 Hz while acquiring)
  int burst = 1;
  Duration converge_within = seconds(120);
};

/// open_rig(), then starts the rig's clock sync and lets time pass until its estimate has
/// converged: what a procedure that stamps or fires through the rig needs before its first pulse.
/// Throws DeviceError naming `who` when the estimate does not converge in time.
std::unique_ptr<RigDevice> open_synced_rig(const config::Bench& bench, Runtime& runtime,
                                           std::unique_ptr<ClockSyncEstimator> estimator, const std::string& who,
                                           SyncStart start = {});

}  // namespace timerig::rig::host
