#include "rig/host/rig_sync.hpp"

#include <cmath>

namespace timerig::rig::host {

RigSync::RigSync(RigClient& client, std::unique_ptr<ClockSyncEstimator> estimator)
    : client_(client), estimator_(std::move(estimator)) {
  client_.on_exchange([this, alive = std::weak_ptr<bool>(alive_)](const SyncExchange& x) {
    if (alive.expired()) {
      return;
    }
    const bool accepted = estimator_->add(x);
    ++(accepted ? accepted_ : rejected_);
    for (const auto& observer : observers_) {
      observer(x, accepted);
    }
  });
  client_.on_reset([this, alive = std::weak_ptr<bool>(alive_)](const RigIdentity&) {
    if (alive.expired()) {
      return;
    }
    // The rig's counter restarted: every earlier exchange describes a clock that no longer exists.
    estimator_->reset();
    ++resets_;
  });
  // On a real runtime the due ticks come from a pump; a simulated one schedules them as events.
  pump_ = client_.runtime().add_pump([this](Duration /*max_wait*/) {
    if (running_ && !(client_.runtime().now() < next_due_)) {
      tick();
    }
  });
}

RigSync::~RigSync() {
  pump_.reset();
  *alive_ = false;
}

void RigSync::start(double rate_hz, int burst, Duration burst_gap) {
  period_ = from_seconds(1.0 / rate_hz);
  burst_ = std::max(1, burst);
  burst_gap_ = burst_gap;
  running_ = true;
  ++epoch_;
  next_due_ = client_.runtime().now();
  if (client_.runtime().world() != nullptr) {
    schedule_next(next_due_);
  }
}

void RigSync::stop() {
  running_ = false;
  ++epoch_;
}

void RigSync::schedule_next(HostTime when) {
  auto* world = client_.runtime().world();
  const std::uint64_t epoch = epoch_;
  world->scheduler().schedule_at(sim::to_sim(when), [this, epoch, alive = std::weak_ptr<bool>(alive_)] {
    if (alive.expired() || epoch != epoch_ || !running_) {
      return;
    }
    tick();
  });
}

void RigSync::tick() {
  const HostTime now = client_.runtime().now();
  if (!client_.link().is_open()) {
    running_ = false;
    return;
  }
  client_.send_timesync();
  auto* world = client_.runtime().world();
  for (int i = 1; i < burst_; ++i) {
    if (world != nullptr) {
      const std::uint64_t epoch = epoch_;
      world->scheduler().schedule_after(burst_gap_ * i, [this, epoch, alive = std::weak_ptr<bool>(alive_)] {
        if (!alive.expired() && epoch == epoch_ && running_ && client_.link().is_open()) {
          client_.send_timesync();
        }
      });
    }
  }
  Duration period = period_;
  if (acquisition_period_ > Duration{0} && acquisition_period_ < period_ && !estimator_->estimate(now).converged) {
    period = acquisition_period_;
  }
  next_due_ = now + period;
  if (world != nullptr) {
    schedule_next(next_due_);
  }
}

}  // namespace timerig::rig::host
