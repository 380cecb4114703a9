#pragma once
// A bound on a clock-sync estimate's error that holds whatever the path asymmetry (chrony's root
// distance). Neither direction of an exchange can take less than no time, so its offset sample
// lies within half its round trip (the rig's turnaround removed) of the true offset at its
// midpoint. From that exchange to the time asked for, the truth moves by the clock's rate, which
// the estimate knows up to its rate uncertainty. So, for every recent exchange i,
//
//   |estimate(t) - truth(t)| <= rtt_i / 2 + |sample_i - estimate(mid_i)| + dispersion_i(t) + stamp resolution,
//   dispersion_i(t) = rate_sigmas * rate_sigma * |t - mid_i|,
//
// and the bound published is the tightest of them. The one-sigma uncertainty of an estimate says
// how far it scatters about the offset a symmetric path would give; this bound also covers an
// asymmetric one, at the price of being as wide as half the fastest round trip.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig {

struct ErrorBoundConfig {
  /// Exchanges older than this (before the newest) no longer count.
  Duration horizon = seconds(64);
  /// The rate's contribution: this many of its one-sigma uncertainties, times the time elapsed.
  double rate_sigmas = 6.0;
  /// Resolution of the rig's timestamps (one timer tick): T2 and T3 are truncated to it.
  Duration resolution = microseconds(1);
};

class SyncErrorBound {
 public:
  explicit SyncErrorBound(ErrorBoundConfig config = {}) : config_(config) {}

  /// Every exchange that came back (used by the estimator or not: each one bounds the truth).
  void add(const SyncExchange& exchange);
  /// Forgets every exchange (a rig reset: they describe a counter that no longer exists).
  void clear() { exchanges_.clear(); }
  /// The bound on `estimate`'s offset at `at`; nothing when there is no estimate or no exchange.
  [[nodiscard]] std::optional<Duration> at(const SyncEstimate& estimate, HostTime at) const;
  /// The rig's timestamps are ticks of a timer at `timer_hz` (0: keep the configured resolution).
  void set_timer_hz(std::uint32_t timer_hz) {
    if (timer_hz > 0) {
      config_.resolution = Duration{(1000000000LL + timer_hz - 1) / timer_hz};
    }
  }

 private:
  struct Kept {
    std::int64_t mid_ns;
    double sample_ns;
    double half_rtt_ns;
  };
  ErrorBoundConfig config_;
  std::deque<Kept> exchanges_;
};

}  // namespace timerig::rig
