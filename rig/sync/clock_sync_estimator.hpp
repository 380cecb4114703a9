#pragma once
// The interface of the estimators that map rig time to canonical host time from four-timestamp
// ping-pong exchanges (MAVLink TIMESYNC / PTP two-step):
//
//   T1 host sends, T2 rig receives, T3 rig replies, T4 host receives
//   half_rtt = ((T4 - T1) - (T3 - T2)) / 2,  offset = T2 - (T1 + half_rtt)
//
// Several small implementations sit behind it (in the manner of linuxptp's servos): the robust
// estimator the rig uses, and the baselines it is benchmarked against.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "core/time/clock_model.hpp"

namespace timerig::rig {

struct SyncExchange {
  HostTime t1;
  RigTime t2;
  RigTime t3;
  HostTime t4;

  /// Round-trip time spent on the link (the rig's turnaround removed).
  [[nodiscard]] Duration rtt() const { return (t4 - t1) - (t3 - t2); }
  /// Host time at the exchange's midpoint: where its offset sample belongs.
  [[nodiscard]] HostTime midpoint() const { return t1 + (t4 - t1) / 2; }
};

struct SyncEstimate {
  /// host -> rig. offset_at(t) is (rig time - canonical host time) at host time t.
  ClockModel<domain::Host, domain::Rig> model;
  /// One-sigma uncertainty of the offset at the time the estimate was asked for.
  Duration uncertainty{0};
  /// True once the uncertainty is below the estimator's publishing threshold.
  bool converged = false;
  /// Exchanges currently contributing to the fit.
  std::size_t samples_used = 0;
  /// True when the estimator has seen no exchange yet.
  bool empty = true;
};

class ClockSyncEstimator {
 public:
  virtual ~ClockSyncEstimator() = default;
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Feeds one exchange (in arrival order); returns false when it was rejected as an outlier.
  virtual bool add(const SyncExchange& exchange) = 0;
  /// The estimate evaluated at host time `at`.
  [[nodiscard]] virtual SyncEstimate estimate(HostTime at) const = 0;
  /// Forgets everything, as after a rig reset.
  virtual void reset() = 0;
  /// What "converged" means on this link: published as converged once the one-sigma uncertainty
  /// is at most `sigma`. A bench over a slow link (a UART bridge, an emulator) can never reach
  /// the default, made for the rig's USB link. Estimators whose convergence is not an uncertainty
  /// gate (the baselines) keep their own rule.
  virtual void set_convergence_threshold(Duration /*sigma*/) {}
};

}  // namespace timerig::rig
