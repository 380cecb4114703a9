#include "rig/host/rig_sync.hpp"

#include <cmath>

namespace timerig::rig::host {

RigSync::RigSync(RigClient& client, std::unique_ptr<ClockSyncEstimator> estimator)
    : client_(client), estimator_(std::move(estimator)) {
  client_.on_exchange([this, alive = std::weak_ptr<bool>(alive_)](const SyncExchange& x) {
    if (alive.expired()) {
      return;
    }
    for (const BurstPick& pick : bursts_.offer(x)) {
      feed(pick);
    }
  });
  client_.on_reset([this, alive = std::weak_ptr<bool>(alive_)](const RigIdentity&) {
    if (alive.expired()) {
      return;
    }
    // The rig's counter restarted: every earlier exchange describes a clock that no longer exists.
    estimator_->reset();
    bursts_.clear();
    ++resets_;
  });
  if (auto* real = dynamic_cast<RealRuntime*>(&client_.runtime())) {
    pump_ = real->add_pump([this](Duration /*max_wait*/) {
      if (!running_) {
        return;
      }
      const HostTime now = client_.runtime().now();
      // The rest of the burst, one exchange each time its send time has come.
      if (burst_left_ > 0 && !(now < burst_next_) && client_.link().is_open()) {
        client_.send_timesync();
        --burst_left_;
        burst_next_ += burst_gap_;
      }
      if (!(now < next_due_)) {
        tick();
      }
    });
  }
}

RigSync::~RigSync() {
  pump_.reset();
  *alive_ = false;
}

void RigSync::feed(const BurstPick& pick) {
  const bool accepted = estimator_->add(pick.fastest);
  for (const SyncExchange& x : pick.members) {
    const bool used = accepted && x.t1 == pick.fastest.t1 && x.t4 == pick.fastest.t4;
    ++(used ? accepted_ : rejected_);
    for (const auto& observer : observers_) {
      observer(x, used);
    }
  }
}

void RigSync::start(double rate_hz, int burst, Duration burst_gap) {
  period_ = from_seconds(1.0 / rate_hz);
  burst_ = std::max(1, burst);
  burst_gap_ = burst_gap;
  bursts_ = BurstSelector(burst_, burst_gap_);
  running_ = true;
  ++epoch_;
  next_due_ = client_.runtime().now();
  if (client_.runtime().world() != nullptr) {
    schedule_next(next_due_);
  }
}

void RigSync::stop() {
  if (const auto pick = bursts_.flush()) {
    feed(*pick);
  }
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
  // The previous burst's replies are in by now, or lost.
  if (const auto pick = bursts_.flush()) {
    feed(*pick);
  }
  client_.send_timesync();
  auto* world = client_.runtime().world();
  // On a real runtime the pump sends the rest of the burst as its times come.
  burst_left_ = world == nullptr ? burst_ - 1 : 0;
  burst_next_ = now + burst_gap_;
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
