// timerig: measures when things happen on a robot. See README.md.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "cli_registry.hpp"
#include "core/errors.hpp"
#include "core/runtime/stop_signals.hpp"
#include "timerig_version.hpp"

int main(int argc, char** argv) {
  using namespace timerig;
  CLI::App app{"timerig: hardware-in-the-loop timing characterization for robots and UAVs"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kSoftwareVersion));
  auto& verbosity = cli::verbosity();
  app.add_flag("-v,--verbose", verbosity.verbose, "Log more detail");
  app.add_flag("-q,--quiet", verbosity.quiet, "Print only results and errors");

  cli::Runner run;
  cli::register_all_commands(app, run);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : exit_code::bad_input;
  }
  spdlog::set_level(verbosity.verbose ? spdlog::level::debug
                                      : (verbosity.quiet ? spdlog::level::warn : spdlog::level::info));
  if (!run) {
    fmt::print(stderr, "error: no subcommand ran\n");
    return exit_code::bad_input;
  }
  // Ctrl-C and SIGTERM end any procedure at its next step, with its partial record written.
  const StopSignals stop_signals;
  const int code = cli::guarded(run);
  if (StopSignals::raised()) {
    fmt::print(stderr, "interrupted (signal {})\n", StopSignals::signal_number());
    return exit_code::interrupted;
  }
  return code;
}
