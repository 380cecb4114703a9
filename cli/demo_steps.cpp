#include "cli/demo_steps.hpp"

#include <filesystem>
#include <fstream>
#include <functional>

#include <fmt/format.h>

#include "calibration/import_folder.hpp"
#include "cli/cli_common.hpp"
#include "cli/cmd_commission.hpp"
#include "core/config/airframe.hpp"
#include "core/errors.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "procedures/clock_sync/clock_sync.hpp"
#include "procedures/pipeline_latency/pipeline_latency.hpp"
#include "procedures/pps/pps_procedure.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "reports/budget.hpp"
#include "reports/index_page.hpp"
#include "reports/record_report.hpp"
#include "timerig_version.hpp"

namespace timerig::cli {

namespace {
using Step = std::function<DemoStepResult(const DemoOptions&)>;

/// A fresh session of the demo's bench and seed under the given conditions, quiet: the demo
/// prints its own progress lines.
std::unique_ptr<Session> step_session(const DemoOptions& options, const std::string& conditions) {
  SessionOptions o = options.session;
  o.conditions = conditions;
  o.quiet = true;
  return std::make_unique<Session>(o);
}

DemoStepResult pipeline_step(const DemoOptions& options, const std::string& conditions) {
  auto session = step_session(options, conditions);
  const auto rec = procedures::pipeline_latency::run(*session, {});
  const auto j = rec.to_json();
  std::string summary = fmt::format("p99 {:.2f} ms", j["results"]["latency_ms"]["p99"].get<double>());
  if (j["results"].contains("endurance")) {
    summary += j["results"]["endurance"]["creeping"].get<bool>() ? ", p99 creeps" : ", p99 stable";
  }
  return {"pipeline_latency/" + conditions, write_outputs(rec, *session), summary, exit_code_for(rec)};
}

DemoStepResult budget_step(const DemoOptions& options) {
  auto session = step_session(options, "cold");
  const auto spec = reports::load_budget(std::string(kSourceDir) + "/fixtures/budgets/uav-obstacle-avoidance.yaml");
  const auto result = reports::compose(spec);
  auto rec = reports::budget_record(spec, result, session->provenance(), std::nullopt);
  const auto now = session->runtime().wall_clock().utc_iso();
  rec.set_times(now, now);
  return {"budget", write_outputs(rec, *session),
          fmt::format("p99 {:.1f} ms vs sum of p99s {:.1f} ms, {}", result.p99_ms, result.sum_of_p99_ms,
                      result.closes ? "closes" : "does not close"),
          exit_code_for(rec)};
}

std::vector<std::pair<std::string, Step>> demo_steps() {
  // Procedures join this list as they land; each runs on its own fresh session of the same bench
  // and seed so that the steps stay independent and each record is reproducible on its own.
  std::vector<std::pair<std::string, Step>> steps;
  steps.emplace_back("clock sync", [](const DemoOptions& o) {
    auto owned = step_session(o, o.session.conditions);
    Session& session = *owned;
    procedures::clock_sync::SyncOptions sync;
    sync.duration = seconds(120);
    const auto run = procedures::clock_sync::run(session, sync);
    const auto& s = run.summary;
    return DemoStepResult{"clock_sync", write_outputs(run.record, session),
                          fmt::format("offset {:.1f} us, drift {:+.3f} ppm, +/-{:.1f} us", s.final.offset_us,
                                      s.final.drift_ppm, s.final.uncertainty_us),
                          exit_code_for(run.record)};
  });
  steps.emplace_back("pps", [](const DemoOptions& o) {
    auto owned = step_session(o, o.session.conditions);
    Session& session = *owned;
    procedures::pps::PpsOptions p;
    p.duration = seconds(600);
    const auto record = procedures::pps::run(session, p);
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
    auto owned = step_session(o, o.session.conditions);
    Session& session = *owned;
    const auto record = procedures::trigger_sync::run(session, procedures::trigger_sync::TriggerSyncOptions{});
    const auto& r = record.results();
    const std::string summary = fmt::format("matched {}/{} delay {:.1f} us", r.value("matched", 0),
                                            r.value("triggers", 0), r.value("trigger_delay_mean_us", 0.0));
    return DemoStepResult{"trigger_sync", write_outputs(record, session), summary, exit_code_for(record)};
  });
  steps.emplace_back("camera-latency", [](const DemoOptions& o) {
    namespace cl = procedures::camera_latency;
    auto session = step_session(o, o.session.conditions);
    const auto record = cl::run(*session, cl::options_from_bench(session->bench(), 0));
    DemoStepResult result{"camera_latency", write_outputs(record, *session), "", exit_code_for(record)};
    const auto& r = record.results();
    result.summary = r.contains("shutter")
                         ? fmt::format("{} shutter, t_measure->arrival p99 {:.2f} ms", r["shutter"].get<std::string>(),
                                       r["measure_to_arrival_us"]["p99"].get<double>() / 1e3)
                         : std::string("failed: see the record's error");
    return result;
  });
  steps.emplace_back("commission", commission_demo_step);
  steps.emplace_back("pipeline latency (cold)", [](const DemoOptions& o) { return pipeline_step(o, "cold"); });
  steps.emplace_back("pipeline latency (loaded)", [](const DemoOptions& o) { return pipeline_step(o, "loaded"); });
  steps.emplace_back("pipeline latency (endurance, 1 h simulated)",
                     [](const DemoOptions& o) { return pipeline_step(o, "endurance"); });
  steps.emplace_back("latency budget (UAV obstacle avoidance)", budget_step);
  return steps;
}

/// The combined report: an index of every step's page, each page re-rendered with a link back.
std::string write_index(const DemoOptions& options, const std::vector<DemoStepResult>& results) {
  namespace fs = std::filesystem;
  const fs::path dir(options.session.out_dir);
  std::vector<reports::IndexEntry> entries;
  std::vector<nlohmann::json> records;
  for (const auto& r : results) {
    if (r.record_path.empty()) {
      continue;
    }
    const auto j = reports::load_record(r.record_path);
    const fs::path p(r.record_path);
    reports::ReportExtras extras;
    extras.index_href = fs::relative(dir / "index.html", p.parent_path()).generic_string();
    const auto files = reports::write_record_report(j, p.parent_path().string(), p.stem().string(), extras);
    entries.push_back({j, fs::relative(files.html, dir).generic_string()});
    records.push_back(j);
  }
  const std::string footer = fmt::format(
      "<p class=\"muted\">Bench {}, seed {}, software {}.</p>", options.session.bench_path,
      options.session.seed ? std::to_string(*options.session.seed) : std::string("from the bench"), kSoftwareVersion);
  const fs::path index = dir / "index.html";
  std::ofstream out(index);
  out << reports::render_index_html("timerig demo: mocked bench session", entries, reports::history_plots(records),
                                    footer);
  if (!out) {
    throw fs::filesystem_error("cannot write", index, std::make_error_code(std::errc::io_error));
  }
  return index.string();
}
}  // namespace

int run_demo(const DemoOptions& options) {
  return guarded([&] {
    // Validate both inputs before anything runs, so a typo fails in a second, not mid-session.
    Session probe(options.session);
    (void)config::Airframe::load(options.airframe_path);
    std::filesystem::create_directories(options.session.out_dir);

    const auto steps = demo_steps();
    int worst = 0;
    std::vector<DemoStepResult> results;
    std::size_t i = 0;
    for (const auto& [name, step] : steps) {
      ++i;
      if (!options.session.quiet) {
        fmt::print("[{}/{}] {} ...\n", i, steps.size(), name);
        std::fflush(stdout);
      }
      results.push_back(step(options));
      worst = std::max(worst, results.back().exit_code);
      if (!options.session.quiet) {
        fmt::print("      {} -> {}\n", results.back().summary, results.back().record_path);
      }
    }
    const std::string index = write_index(options, results);
    fmt::print("\n{:<34} {:<56} {}\n", "step", "result", "exit");
    for (const auto& r : results) {
      fmt::print("{:<34} {:<56} {}\n", r.procedure, r.summary, r.exit_code);
    }
    fmt::print("\nreport: {}\n", index);
    // Every record of the session goes into the calibration store (default: an SQLite file beside
    // the records); records a step already stored (commissioning with --db) are skipped.
    const std::string url =
        options.db_url.empty() ? "sqlite://" + options.session.out_dir + "/calibration.sqlite" : options.db_url;
    auto store = calibration::open_store(url);
    const auto stored = calibration::import_folder(*store, options.session.out_dir);
    fmt::print("DB: {} ({} record(s) and {} calibration value(s) stored now{})\n", url, stored.imported, stored.values,
               stored.already_stored > 0 ? fmt::format(", {} already there", stored.already_stored) : "");
    return worst;
  });
}

}  // namespace timerig::cli
