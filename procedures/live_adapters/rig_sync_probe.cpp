#include "procedures/live_adapters/rig_sync_probe.hpp"

#include <algorithm>
#include <cmath>

namespace timerig::procedures::live_adapters {

Duration exchange_offset(const rig::SyncExchange& x) { return x.t2.since_epoch() - x.t1.since_epoch() - x.rtt() / 2; }

namespace {
double excess(const procedures::monitor::SyncReading& r) {
  return std::abs(r.residual_us) - r.allowance_us.value_or(0.0);
}
}  // namespace

RigSyncProbe::RigSyncProbe(rig::host::RigSync& sync, ExchangeSink on_exchange) {
  sync.observe([state = state_, &sync, on_exchange](const rig::SyncExchange& x, bool /*accepted*/) {
    ++state->exchanges;
    if (on_exchange) {
      on_exchange(x.t4, x.rtt());
    }
    const Duration rtt = x.rtt();
    auto& fastest = state->fastest;
    if (fastest.size() < kFastest || rtt < fastest.back()) {
      fastest.insert(std::upper_bound(fastest.begin(), fastest.end(), rtt), rtt);
      if (fastest.size() > kFastest) {
        fastest.pop_back();
      }
    }
    if (state->prediction && !state->prediction->empty) {
      const auto& before = *state->prediction;
      const HostTime mid = x.midpoint();
      procedures::monitor::SyncReading r;
      r.residual_us = to_microseconds(exchange_offset(x) - before.model.offset_at(mid));
      // The prediction's sigma at the exchange: the estimate's own, or its model's grown to `mid`.
      r.uncertainty_us =
          std::max(to_microseconds(before.uncertainty), to_microseconds(before.model.uncertainty_at(mid)));
      r.converged = before.converged;
      r.allowance_us = to_microseconds(rtt - fastest.front()) / 2.0 + to_microseconds(fastest.back() - fastest.front());
      state->latest = r;
      if (!state->worst_since_probe || excess(r) > excess(*state->worst_since_probe)) {
        state->worst_since_probe = r;
      }
    }
    // What the estimator now predicts is what the next exchange is checked against. After a
    // reset the estimator starts empty, so the exchanges until it has a fit are not checked.
    state->prediction = sync.estimate(x.t4);
  });
}

procedures::monitor::SyncProbe RigSyncProbe::probe() {
  return [state = state_]() -> std::optional<procedures::monitor::SyncReading> {
    auto r = state->worst_since_probe;
    state->worst_since_probe.reset();
    return r;
  };
}

}  // namespace timerig::procedures::live_adapters
