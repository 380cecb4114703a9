#pragma once
// The clock-sync procedure behind `timerig sync`: runs ping-pong exchanges with the rig for a
// duration, publishes the estimate once a second (offset rig - host, drift, uncertainty,
// convergence, the last RTT) and ends with a record. On a simulated rig every second also carries
// the simulator's true offset, which the estimator never sees, and the record judges the estimate
// against it: p99 error after convergence, time to converge, band violations, re-convergence after
// resets.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/record/record.hpp"
#include "rig/host/rig_sync.hpp"
#include "rig/sync/clock_sync_estimator.hpp"
#include "rig/sync/sync_schedule.hpp"
#include "session/session.hpp"

namespace timerig::procedures::clock_sync {

struct SyncSecond {
  double t_host_s = 0;
  double offset_us = 0;  ///< rig time - canonical host time
  double drift_ppm = 0;
  double drift_sigma_ppm = 0;  ///< one sigma of the drift
  /// One sigma of the offset's scatter about what a symmetric path gives: it excludes the path
  /// asymmetry, which no ping-pong exchange can see.
  double uncertainty_us = 0;
  /// |offset - truth| is at most this whatever the asymmetry (rig::SyncErrorBound); none before
  /// the first exchange.
  std::optional<double> error_bound_us;
  bool converged = false;
  std::optional<double> rtt_us;           ///< the last exchange's RTT in this second, if any
  std::optional<double> truth_offset_us;  ///< simulated rigs only
  std::optional<double> truth_drift_ppm;  ///< simulated rigs only
  std::size_t samples_used = 0;
  bool empty = true;
};

/// One exchange as the rig reported it: host stamps in ns, rig stamps in timer ticks.
struct ExchangeRow {
  std::int64_t t1_ns = 0;
  std::uint64_t t2_ticks = 0;
  std::uint64_t t3_ticks = 0;
  std::int64_t t4_ns = 0;
  bool accepted = false;
};

struct SyncOptions {
  Duration duration = seconds(600);
  double rate_hz = rig::kDefaultSyncSchedule.rate_hz;
  /// Exchanges per tick; the fastest of each goes to the estimator.
  int burst = rig::kDefaultSyncSchedule.burst;
  /// Exchange rate while not converged (start, after a reset); 0 keeps `rate_hz` throughout.
  double acquisition_rate_hz = rig::host::kAcquisitionRateHz;
  std::string estimator = "robust";
  /// Errors are judged against this band: |estimate - truth| <= band_sigmas * uncertainty.
  double band_sigmas = 3.0;
  std::function<void(const SyncSecond&)> on_second;
  /// Every exchange, with whether the estimator used it.
  std::function<void(const ExchangeRow&)> on_exchange;
};

struct SyncSummary {
  std::size_t seconds = 0;
  std::size_t exchanges = 0;
  std::size_t accepted = 0;
  std::size_t rejected = 0;
  std::size_t resets = 0;
  std::optional<double> convergence_time_s;  ///< first convergence, from the start
  /// After each reset: seconds until converged again (nothing if it never did).
  std::vector<std::optional<double>> reconvergence_s;
  std::optional<double> p99_error_us;  ///< converged seconds, simulated rigs only
  std::optional<double> max_error_us;
  std::size_t band_checked = 0;
  std::size_t band_violations = 0;
  /// Converged seconds with |offset - truth| above their error bound (simulated rigs only).
  std::size_t bound_violations = 0;
  SyncSecond final;
};

struct SyncRun {
  record::Record record;
  SyncSummary summary;
  std::vector<SyncSecond> seconds;
};

/// One second as JSON: the record's raw seconds and the lines of `timerig sync --json-lines`.
nlohmann::json sync_second_json(const SyncSecond& s);

/// Runs the procedure on the session's rig. Device failures end it with a partial record; a run
/// whose estimate never converged fails.
SyncRun run(Session& session, const SyncOptions& options);

}  // namespace timerig::procedures::clock_sync
