#pragma once
// The steps of the clock-sync procedure, in the order run() takes them: acquire (the exchanges and
// the once-a-second estimates, from the session's rig), analyse (convergence, and against a
// simulated rig's truth the error and its band), record (measurements, results, the rig unit's
// calibration, plots).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/record/record.hpp"
#include "procedures/clock_sync/clock_sync.hpp"
#include "session/session.hpp"

namespace timerig::procedures::clock_sync {

/// What a run acquired, however it ended (a lost rig leaves the seconds before it).
struct Acquisition {
  std::vector<SyncSecond> seconds;
  std::vector<double> reset_times;
  /// Convergence is tracked per exchange, not per published second, so its time is not rounded up.
  std::vector<std::pair<double, bool>> convergence_changes;
  std::size_t exchanges = 0;
  std::size_t accepted = 0;
  std::size_t rejected = 0;
  std::size_t resets = 0;
  double start_s = 0;
  std::string rig_serial;  ///< empty when the rig never answered
  bool simulated = false;  ///< the rig has a ground truth (the sim rig)
};

/// The phases "connect" and "synchronise" (into `rec`): the session's rig and its clock sync.
Acquisition acquire(Session& session, const SyncOptions& options, record::Record& rec);
/// Convergence, reconvergence after resets, and the error against the truth where there is one.
SyncSummary analyse(const Acquisition& acquisition, const SyncOptions& options);
/// Measurements, results, calibration and plots of the run.
void write_record(record::Record& rec, const Acquisition& acquisition, const SyncSummary& summary,
                  const SyncOptions& options);

}  // namespace timerig::procedures::clock_sync
