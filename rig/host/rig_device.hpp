#pragma once
// The rig as a session sees it, built from the bench's `rig:` section: the link (any backend of
// rig_link_registry.hpp), the protocol client, background clock sync, and pulse outputs per
// channel for the devices wired to it (`led: {driver: rig, channel: N}`).
//
// Any driver also takes `lead_time_ms` (how far ahead pulses must be requested; default 100) and
// `converge_us` (the sync uncertainty at which the estimate counts as converged; default 15, the
// robust estimator's gate for a USB link; a UART bridge or QEMU needs milliseconds).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/device_context.hpp"
#include "drivers/output/pulse_output.hpp"
#include "rig/host/link.hpp"
#include "rig/host/rig_client.hpp"
#include "rig/host/rig_ground_truth.hpp"
#include "rig/host/rig_link_registry.hpp"
#include "rig/host/rig_sync.hpp"
#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig::host {

class RigDevice final : public drivers::RigChannels {
 public:
  RigDevice(RigLink link, Runtime& runtime, std::unique_ptr<ClockSyncEstimator> estimator, std::string driver,
            Duration lead_time);
  ~RigDevice() override;
  RigDevice(const RigDevice&) = delete;
  RigDevice& operator=(const RigDevice&) = delete;

  [[nodiscard]] RigClient& client() { return *client_; }
  [[nodiscard]] RigSync& sync() { return *sync_; }
  [[nodiscard]] Link& link() { return *link_.link; }
  /// Throws a lost-device error (which procedures turn into a partial record) once the link is gone.
  void ensure_connected() const;
  [[nodiscard]] const std::string& driver() const { return driver_; }
  [[nodiscard]] Duration lead_time() const { return lead_time_; }

  /// A PulseOutput on output `channel`, scheduling in canonical time through the sync estimate.
  std::unique_ptr<drivers::PulseOutput> pulse_output(std::uint8_t channel, std::string name) override;
  /// Fired-pulse reports of one channel (the client's reports, sorted out per channel).
  std::vector<RigPulseReport> take_pulses(std::uint8_t channel);
  /// Captured edges of one input channel (the client's edges, sorted out per channel).
  std::vector<RigEdge> take_edges(std::uint8_t channel);

  /// The simulated rig's truth (for tests and truth columns; never for an estimator), or null on hardware.
  [[nodiscard]] RigGroundTruth* ground_truth() { return link_.truth; }

 private:
  RigLink link_;
  Runtime::PumpRegistration pump_;  // the real runtime polls the link while this device lives
  std::unique_ptr<RigClient> client_;
  std::unique_ptr<RigSync> sync_;
  std::string driver_;
  Duration lead_time_;
  std::map<std::uint8_t, std::vector<RigPulseReport>> pulses_by_channel_;
  std::map<std::uint8_t, std::vector<RigEdge>> edges_by_channel_;
};

/// The keys every `rig:` section takes, whatever its driver.
struct RigSettings {
  Duration lead_time = milliseconds(100);
  std::optional<Duration> converge;
};

/// A checked `rig:` section: its settings and the step that opens its link (nothing opened yet).
struct RigSpec {
  std::string driver;
  RigSettings settings;
  RigLinkRegistry::Opener open_link;
};

/// Checks the bench's `rig:` section (rig/rig_links.cpp: every link backend). BadInput for a bad section.
RigSpec parse_rig(const config::Bench& bench);

/// Opens the rig's link, says hello, and returns the rig ready for sync. DeviceError when the rig
/// cannot be opened or does not answer.
std::unique_ptr<RigDevice> open_rig(const RigSpec& spec, Runtime& runtime,
                                    std::unique_ptr<ClockSyncEstimator> estimator);
/// parse_rig() and open_rig() in one (rig/rig_links.cpp).
std::unique_ptr<RigDevice> open_rig(const config::Bench& bench, Runtime& runtime,
                                    std::unique_ptr<ClockSyncEstimator> estimator);

struct SyncStart {
  double rate_hz = 2.0;  ///< exchanges per second once converged (4 Hz while acquiring)
  int burst = 1;
  Duration converge_within = seconds(120);
};

/// Starts the rig's clock sync (unless it runs already) and lets time pass until its estimate has
/// converged: what a device that stamps or fires through the rig needs before its first pulse.
/// Throws DeviceError when the estimate does not converge in time or a stop is requested.
void await_sync(RigDevice& rig, Runtime& runtime, SyncStart start = {});

/// open_rig(), then await_sync(): for tests and tools that need a synced rig alone (rig/rig_links.cpp).
std::unique_ptr<RigDevice> open_synced_rig(const config::Bench& bench, Runtime& runtime,
                                           std::unique_ptr<ClockSyncEstimator> estimator, SyncStart start = {});

}  // namespace timerig::rig::host
