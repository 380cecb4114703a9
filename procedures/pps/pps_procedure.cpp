#include "procedures/pps/pps_procedure.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "procedures/conditions/conditions.hpp"
#include "procedures/pps/steps.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sync/make_estimator.hpp"

namespace timerig::procedures::pps {

record::Record run(Session& session, const PpsOptions& options) {
  (void)rig::make_clock_sync_estimator(options.estimator);  // an unknown kind fails before anything runs
  session.use_rig({.estimator = options.estimator});
  procedures::conditions::ConditionsScope conditions(session, "pps");
  record::Record rec("pps", "1.0", session.provenance());
  const HostStampLatency host_latency = declared_host_latency(session.bench().device("pps"));
  rec.subject() = {"pps_source", "", ""};
  const std::string started = session.runtime().wall_clock().utc_iso();
  auto clock_s = [&session] { return session.elapsed_s(); };

  Acquired a;
  const bool acquired = rec.phase("acquire", clock_s, [&] {
    const auto& host = session.pps();
    rec.subject() = {"pps_source", host.model, host.unit};
    acquire(session, options, a);
  });
  if (!acquired && !rec.partial()) {
    conditions.finish(rec, session.runtime().now());
    session.finish(rec, started);
    return rec;
  }
  rec.provenance().rig_serial = a.rig_serial;
  rec.provenance().rig_firmware = a.rig_firmware;
  rec.provenance().rig_link = a.rig_link;

  std::vector<SourceAnalysis> sources;
  std::optional<TruthCheckResult> truth;
  rec.phase("analyse", clock_s, [&] {
    try {
      sources = analyse_sources(a, options, host_latency, truth);
    } catch (const BadInput& e) {
      if (!rec.partial()) {
        throw;
      }
      // The device went before there was enough to analyse: the partial record says what came.
      rec.note(std::string("nothing analysed: ") + e.what());
      truth.reset();
    }
  });
  if (sources.empty()) {
    conditions.finish(rec, session.runtime().now());
    session.finish(rec, started);
    return rec;
  }

  write_record(rec, a, sources, truth, options);
  conditions.finish(rec, session.runtime().now());
  session.finish(rec, started);
  return rec;
}

}  // namespace timerig::procedures::pps
