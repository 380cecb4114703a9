#pragma once
// Clock sync running in the background of a session: a timesync exchange every 1/rate seconds
// (bursts allowed), each reply fed to the estimator, the estimator reset when the rig resets. It is
// driven by the Runtime: events of the simulated world's scheduler, or a pump of the real runtime,
// so a procedure that only waits still keeps the clock model fresh.

#include <functional>
#include <memory>
#include <vector>

#include "core/runtime/runtime.hpp"
#include "rig/host/rig_client.hpp"
#include "rig/sync/burst_selector.hpp"
#include "rig/sync/clock_sync_estimator.hpp"
#include "rig/sync/sync_schedule.hpp"

namespace timerig::rig::host {

/// The exchange rate while the estimate is not converged, unless a caller asks for another:
/// fast enough that convergence takes seconds (chrony's iburst), slow enough for any link.
inline constexpr double kAcquisitionRateHz = 4.0;

class RigSync {
 public:
  /// Called for every exchange with whether the estimator used it (of a burst, only the fastest
  /// exchange is offered to it), once its burst is finished.
  using Observer = std::function<void(const SyncExchange&, bool accepted)>;

  RigSync(RigClient& client, std::unique_ptr<ClockSyncEstimator> estimator);
  ~RigSync();
  RigSync(const RigSync&) = delete;
  RigSync& operator=(const RigSync&) = delete;

  /// Starts periodic exchanges at `rate_hz`, `burst` exchanges each time, spaced `burst_gap` apart;
  /// the fastest exchange of each burst goes to the estimator.
  void start(double rate_hz, int burst = 1, Duration burst_gap = kDefaultSyncSchedule.burst_gap);
  void start(const SyncSchedule& schedule) { start(schedule.rate_hz, schedule.burst, schedule.burst_gap); }
  /// While the estimate is not converged (at start and after a reset), exchange at this faster
  /// rate instead, as chrony's iburst does: convergence then takes seconds of exchanges, not
  /// tens. 0 (or a rate not above the normal one) keeps the normal rate throughout.
  void set_acquisition_rate(double rate_hz) {
    acquisition_period_ = rate_hz > 0 ? from_seconds(1.0 / rate_hz) : Duration{0};
  }
  void stop();
  [[nodiscard]] bool running() const { return running_; }

  [[nodiscard]] SyncEstimate estimate(HostTime at) const { return estimator_->estimate(at); }
  [[nodiscard]] const ClockSyncEstimator& estimator() const { return *estimator_; }
  void observe(Observer observer) { observers_.push_back(std::move(observer)); }
  /// Exchanges the estimator used, and the others (rejected, or not the fastest of their burst).
  [[nodiscard]] std::uint64_t accepted() const { return accepted_; }
  [[nodiscard]] std::uint64_t rejected() const { return rejected_; }
  [[nodiscard]] std::uint64_t resets() const { return resets_; }

 private:
  void tick();
  void schedule_next(HostTime when);
  void feed(const BurstPick& pick);

  RigClient& client_;
  std::unique_ptr<ClockSyncEstimator> estimator_;
  std::vector<Observer> observers_;
  BurstSelector bursts_{1, kDefaultSyncSchedule.burst_gap};
  Duration period_{seconds(1)};
  Duration acquisition_period_{0};
  Duration burst_gap_{milliseconds(5)};
  int burst_ = 1;
  bool running_ = false;
  HostTime next_due_;
  int burst_left_ = 0;  // exchanges of the current burst still to send (real runtime)
  HostTime burst_next_;
  std::uint64_t accepted_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t resets_ = 0;
  // Shared with scheduled events and client callbacks that may outlive this object.
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
  std::uint64_t epoch_ = 0;         // bumps on start/stop so stale scheduled ticks do nothing
  Runtime::PumpRegistration pump_;  // due ticks on a real runtime, while this object lives
};

}  // namespace timerig::rig::host
