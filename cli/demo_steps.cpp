#include "cli/demo_steps.hpp"

#include <filesystem>
#include <fstream>
#include <functional>

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "core/config/airframe.hpp"
#include "core/errors.hpp"
#include "procedures/pipeline_latency/pipeline_latency.hpp"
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
  const auto rec = procedures::run_pipeline_latency(*session, {});
  const auto j = rec.to_json();
  std::string summary = fmt::format("p99 {:.2f} ms", j["results"]["latency_ms"]["p99"].get<double>());
  if (j["results"].contains("endurance")) {
    summary += j["results"]["endurance"]["creeping"].get<bool>() ? ", p99 creeps" : ", p99 stable";
  }
  return {"pipeline-latency/" + conditions, write_outputs(rec, *session), summary, exit_code_for(rec)};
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
  return {
      {"pipeline latency (cold)", [](const DemoOptions& o) { return pipeline_step(o, "cold"); }},
      {"pipeline latency (loaded)", [](const DemoOptions& o) { return pipeline_step(o, "loaded"); }},
      {"pipeline latency (endurance, 1 h simulated)",
       [](const DemoOptions& o) { return pipeline_step(o, "endurance"); }},
      {"latency budget (UAV obstacle avoidance)", budget_step},
  };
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
    if (options.db_url.empty()) {
      fmt::print("DB: not written: this binary has no calibration DB module (records are in {})\n",
                 options.session.out_dir);
    } else {
      fmt::print("DB: --db {} ignored: this binary has no calibration DB module\n", options.db_url);
    }
    return worst;
  });
}

}  // namespace timerig::cli
