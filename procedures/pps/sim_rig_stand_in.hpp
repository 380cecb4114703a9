#pragma once
// A minimal simulated rig for the PPS procedure: its free-running timer (an Oscillator with the
// bench's `rig.mock` offset, drift and random walk), an input-capture channel on that timer, and a
// ping-pong link whose one-way delays have a base latency, queueing jitter, RTT spikes, loss and a
// host->rig asymmetry (`rig.mock.link`). It reads only the keys it needs from the rig section and
// stands in until the procedure is wired to the rig's own host client.

#include <memory>
#include <utility>
#include <vector>

#include "core/config/bench.hpp"
#include "core/sim/oscillator.hpp"
#include "core/sim/sim_world.hpp"
#include "drivers/pps/sim_edge_observers.hpp"
#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::pps {

struct SimLinkParams {
  Duration latency = microseconds(400);
  Duration jitter = microseconds(200);  ///< mean of the exponential queueing delay per direction
  double spike_prob = 0.0;
  double spike_min_ms = 20.0;
  double spike_max_ms = 50.0;
  Duration asymmetry{0};  ///< extra host->rig delay
  double loss_prob = 0.0;
  Duration turnaround = microseconds(30);
};

class SimRigStandIn {
 public:
  SimRigStandIn(sim::SimWorld& world, const config::DeviceConfig& rig);

  [[nodiscard]] const std::string& serial() const { return serial_; }
  [[nodiscard]] sim::Oscillator& clock() { return clock_; }
  [[nodiscard]] const SimLinkParams& link() const { return link_; }
  /// Starts one exchange now; its four stamps arrive at T4 (or never, when lost).
  void start_exchange();
  std::vector<rig::SyncExchange> take_exchanges() { return std::exchange(done_, {}); }
  /// An input-capture channel of this rig's timer.
  std::unique_ptr<drivers::SimRigEdgeSource> capture(int channel);

 private:
  Duration one_way(bool host_to_rig);
  sim::SimWorld& world_;
  std::string serial_;
  sim::Oscillator clock_;
  SimLinkParams link_;
  sim::Rng rng_;
  std::vector<rig::SyncExchange> done_;
};

}  // namespace timerig::pps
