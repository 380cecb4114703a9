#include "cli/demo_steps.hpp"

#include <filesystem>
#include <functional>

#include <fmt/format.h>

#include "calibration/import_folder.hpp"
#include "cli/cmd_commission.hpp"
#include "core/config/airframe.hpp"
#include "core/errors.hpp"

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
  // The calibration store's step stays last: it stores the records the steps before it wrote.
  return {
      {"commission", commission_demo_step},
      {"calibration-db", store_session_records},
  };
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
