#include "procedures/clock_sync/clock_sync.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "procedures/clock_sync/steps.hpp"
#include "procedures/conditions/conditions.hpp"
#include "rig/sync/make_estimator.hpp"

namespace timerig::procedures::clock_sync {

namespace {
constexpr const char* kProcedure = "clock_sync";
constexpr const char* kVersion = "2";
}  // namespace

SyncRun run(Session& session, const SyncOptions& options) {
  if (options.rate_hz <= 0 || options.rate_hz > 1000) {
    throw BadInput(fmt::format("--rate: got {}, expected a rate in (0, 1000] Hz", options.rate_hz));
  }
  if (options.duration <= Duration{0}) {
    throw BadInput("--duration: expected a positive duration");
  }
  (void)rig::make_clock_sync_estimator(options.estimator);  // an unknown kind fails before anything runs
  session.use_rig({.estimator = options.estimator});
  procedures::conditions::ConditionsScope conditions(session, "sync");
  record::Record rec(kProcedure, kVersion, session.provenance());
  const std::string started = session.runtime().wall_clock().utc_iso();

  Acquisition acquisition = acquire(session, options, rec);
  const SyncSummary summary = analyse(acquisition, options);
  write_record(rec, acquisition, summary, options);

  conditions.finish(rec, session.runtime().now());
  session.finish(rec, started);
  return SyncRun{std::move(rec), summary, std::move(acquisition.seconds)};
}

}  // namespace timerig::procedures::clock_sync
