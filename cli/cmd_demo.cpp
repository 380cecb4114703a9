// `timerig demo`: the main job. A complete mocked bench session: every procedure that exists runs on
// the mock bench, in order, and the session ends by printing where its records and report are.

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "cli/demo_steps.hpp"
#include "timerig_version.hpp"

namespace timerig::cli {

void register_demo(CLI::App& app, Runner& run) {
  auto options = std::make_shared<DemoOptions>();
  options->session.bench_path = std::string(kSourceDir) + "/fixtures/benches/mock.yaml";
  options->session.out_dir = "out/demo";
  auto* sub = app.add_subcommand("demo", "Run a complete mocked bench session (every procedure, DB, report)");
  add_session_options(*sub, options->session, /*bench_required=*/false);
  sub->add_option("--airframe", options->airframe_path, "Airframe for the commissioning step")->capture_default_str();
  sub->add_option("--db", options->db_url, "Calibration DB URL (default: sqlite in --out)");
  sub->callback([options, &run] {
    options->session.verbose = verbosity().verbose;
    options->session.quiet = verbosity().quiet;
    run = [options] { return run_demo(*options); };
  });
  options->airframe_path = std::string(kSourceDir) + "/fixtures/airframes/quad-mock.yaml";
}

}  // namespace timerig::cli
