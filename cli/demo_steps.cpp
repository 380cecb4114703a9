#include "cli/demo_steps.hpp"

#include <filesystem>
#include <functional>

#include <fmt/format.h>

#include "calibration/import_folder.hpp"
#include "cli/cli_common.hpp"
#include "cli/cmd_commission.hpp"
#include "core/config/airframe.hpp"
#include "core/errors.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "procedures/clock_sync/clock_sync.hpp"
#include "procedures/pps/pps_procedure.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"

namespace timerig::cli {

namespace {
using Step = std::function<DemoStepResult(const DemoOptions&)>;

/// The session's last step: every record in --out goes into the calibration store (--db, default an
/// SQLite file in --out), skipping those their procedure already stored.
DemoStepResult store_session_records(const DemoOptions& options) {
  const std::string url =
      options.db_url.empty() ? "sqlite://" + options.session.out_dir + "/calibration.sqlite" : options.db_url;
  auto store = calibration::open_store(url);
  const auto done = calibration::import_folder(*store, options.session.out_dir);
  return {"calibration-db", url,
          fmt::format("{} record(s), {} value(s) stored; {} already there", done.imported, done.values,
                      done.already_stored),
          0};
}

std::vector<std::pair<std::string, Step>> demo_steps() {
  // Procedures join this list as they land; each runs on its own fresh session of the same bench
  // and seed so that the steps stay independent and each record is reproducible on its own.
  std::vector<std::pair<std::string, Step>> steps;
  steps.emplace_back("clock sync", [](const DemoOptions& o) {
    Session session(o.session);
    procedures::SyncOptions sync;
    sync.duration = seconds(120);
    const auto run = procedures::run_clock_sync(session, sync);
    const auto& s = run.summary;
    return DemoStepResult{"clock_sync", write_outputs(run.record, session),
                          fmt::format("offset {:.1f} us, drift {:+.3f} ppm, +/-{:.1f} us", s.final.offset_us,
                                      s.final.drift_ppm, s.final.uncertainty_us),
                          exit_code_for(run.record)};
  });
  steps.emplace_back("pps", [](const DemoOptions& o) {
    Session session(o.session);
    pps::PpsOptions p;
    p.duration = seconds(600);
    const auto record = pps::run_pps(session, p);
    const auto& r = record.results();
    std::string summary =
        fmt::format("missed {} spurious {}", r.value("missed_pulses", 0), r.value("spurious_pulses", 0));
    if (r.contains("oscillator_ppm")) {
      summary += fmt::format(" osc {:+.3f} ppm", r["oscillator_ppm"]["value"].get<double>());
    }
    if (r.contains("asymmetry_us")) {
      summary += fmt::format(" asym {:.0f} us", r["asymmetry_us"]["value"].get<double>());
    }
    return DemoStepResult{"pps", write_outputs(record, session), summary, exit_code_for(record)};
  });
  steps.emplace_back("trigger-sync", [](const DemoOptions& o) {
    Session session(o.session);
    const auto record = trigger_sync::run_trigger_sync(session, trigger_sync::TriggerSyncOptions{});
    const auto& r = record.results();
    const std::string summary = fmt::format("matched {}/{} delay {:.1f} us", r.value("matched", 0),
                                            r.value("triggers", 0), r.value("trigger_delay_mean_us", 0.0));
    return DemoStepResult{"trigger-sync", write_outputs(record, session), summary, exit_code_for(record)};
  });
  steps.emplace_back("camera-latency", [](const DemoOptions& o) {
    namespace cl = procedures::camera_latency;
    auto session = open_session(o.session);
    const auto record = cl::run(*session, cl::options_from_bench(session->bench(), 0));
    DemoStepResult result{"camera-latency", write_outputs(record, *session), "", exit_code_for(record)};
    const auto& r = record.results();
    result.summary = r.contains("shutter")
                         ? fmt::format("{} shutter, t_measure->arrival p99 {:.2f} ms", r["shutter"].get<std::string>(),
                                       r["measure_to_arrival_us"]["p99"].get<double>() / 1e3)
                         : std::string("failed: see the record's error");
    return result;
  });
  // The calibration store's step stays last: it stores the records the steps before it wrote.
  steps.emplace_back("commission", commission_demo_step);
  steps.emplace_back("calibration-db", store_session_records);
  return steps;
}
}  // namespace

int run_demo(const DemoOptions& options) {
  // Validate both inputs before anything runs, so a typo fails in a second, not mid-session.
  Session probe(options.session);
  (void)config::Airframe::load(options.airframe_path);
  std::filesystem::create_directories(options.session.out_dir);

  const auto steps = demo_steps();
  if (steps.empty()) {
    throw BadInput("demo: no procedures are built into this binary");
  }
  int worst = 0;
  std::vector<DemoStepResult> results;
  for (const auto& [name, step] : steps) {
    if (!options.session.quiet) {
      fmt::print("== {}\n", name);
    }
    results.push_back(step(options));
    worst = std::max(worst, results.back().exit_code);
  }
  for (const auto& r : results) {
    fmt::print("{:<16} {:<40} {}\n", r.procedure, r.summary, r.record_path);
  }
  return worst;
}

}  // namespace timerig::cli
