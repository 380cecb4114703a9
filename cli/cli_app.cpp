#include "cli/cli_app.hpp"

#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/config/config_error.hpp"
#include "core/errors.hpp"
#include "core/runtime/stop_signals.hpp"
#include "timerig_version.hpp"

namespace timerig::cli {

Verbosity& verbosity() {
  static Verbosity v;
  return v;
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const config::ConfigError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return exit_code::bad_input;
  } catch (const BadInput& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return exit_code::bad_input;
  } catch (const DeviceError& e) {
    fmt::print(stderr, "device error: {}\n", e.what());
    return exit_code::device_failure;
  } catch (const std::filesystem::filesystem_error& e) {
    fmt::print(stderr, "I/O error: {}\n", e.what());
    return exit_code::device_failure;
  }
}

int run_cli(int argc, char** argv, const std::function<void(CLI::App&, Runner&)>& register_commands) {
  CLI::App app{"timerig: hardware-in-the-loop timing characterization for robots and UAVs"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kSoftwareVersion));
  auto& v = verbosity();
  app.add_flag("-v,--verbose", v.verbose, "Log more detail");
  app.add_flag("-q,--quiet", v.quiet, "Print only results and errors");

  Runner run;
  register_commands(app, run);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : exit_code::bad_input;
  }
  spdlog::set_level(v.verbose ? spdlog::level::debug : (v.quiet ? spdlog::level::warn : spdlog::level::info));
  if (!run) {
    fmt::print(stderr, "error: no subcommand ran\n");
    return exit_code::bad_input;
  }
  // Ctrl-C and SIGTERM end any procedure at its next step, with its partial record written.
  const StopSignals stop_signals;
  const int code = guarded(run);
  if (StopSignals::raised()) {
    fmt::print(stderr, "interrupted (signal {})\n", StopSignals::signal_number());
    return exit_code::interrupted;
  }
  return code;
}

}  // namespace timerig::cli
