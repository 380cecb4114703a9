#include "procedures/trigger_sync/trigger_sync_procedure.hpp"

#include "core/errors.hpp"
#include "procedures/conditions/conditions.hpp"
#include "procedures/trigger_sync/camera_acquisition.hpp"
#include "procedures/trigger_sync/steps.hpp"

namespace timerig::procedures::trigger_sync {

namespace {

/// The record every run starts from, whatever happens to its devices later.
record::Record new_record(Session& session) { return {"trigger_sync", "1.0", session.provenance()}; }

/// The analysis and the record of an acquisition: who it ran on, then the steps.
void analyse_into(record::Record& rec, Session& session, const Acquisition& a, const TriggerSyncOptions& options,
                  const std::string& started_utc, bool acquired) {
  rec.subject() = {"camera_model", a.camera_model, ""};
  if (!a.rig_serial.empty()) {
    rec.provenance().rig_serial = a.rig_serial;
    rec.provenance().rig_firmware = a.rig_firmware;
    rec.provenance().rig_link = a.rig_link;
  }
  const Analysis analysis = analyse(rec, session, a, options, acquired);
  write_record(rec, a, analysis);
  session.finish(rec, started_utc);
}

}  // namespace

record::Record analyse_trigger_sync(Session& session, const Acquisition& a, const TriggerSyncOptions& options,
                                    const std::string& started_utc) {
  auto rec = new_record(session);
  analyse_into(rec, session, a, options, started_utc, /*acquired=*/true);
  return rec;
}

record::Record run(Session& session, const TriggerSyncOptions& options) {
  if (!(options.rate_hz > 0) || options.triggers < 3) {
    throw BadInput("trigger-sync: needs --rate-hz > 0 and at least 3 triggers");
  }
  const std::string started = session.runtime().wall_clock().utc_iso();
  (void)session.bench().device("camera");
  procedures::conditions::ConditionsScope conditions(session, "trigger-sync");
  // A device lost mid-run aborts the acquisition; what came before it is still matched and fitted,
  // and the record says it is partial.
  auto rec = new_record(session);
  Acquisition acquisition;
  const bool acquired = rec.phase(
      "acquire", [&session] { return session.elapsed_s(); }, [&] { acquire(session, options, acquisition); });
  conditions.finish(rec, session.runtime().now());
  analyse_into(rec, session, acquisition, options, started, acquired);
  return rec;
}

}  // namespace timerig::procedures::trigger_sync
