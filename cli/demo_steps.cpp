#include "cli/demo_steps.hpp"

#include <filesystem>
#include <functional>

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "core/config/airframe.hpp"
#include "core/errors.hpp"
#include "procedures/clock_sync/clock_sync.hpp"

namespace timerig::cli {

namespace {
using Step = std::function<DemoStepResult(const DemoOptions&)>;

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
