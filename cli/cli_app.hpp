#pragma once
// What every timerig executable does around its subcommands: the global -v/--quiet flags, parsing,
// the log level, Ctrl-C/SIGTERM, and exceptions turned into exit codes with a one-line message.
// timerig-db (db_main.cpp) runs the `db` commands with it, timerig-bench (main.cpp) every command.

#include <functional>

#include <CLI/CLI.hpp>

#include "cli/commands.hpp"

namespace timerig::cli {

/// Global verbosity (-v / --quiet), applied to spdlog and inherited by sessions.
struct Verbosity {
  bool verbose = false;
  bool quiet = false;
};
Verbosity& verbosity();

/// Runs a subcommand body and turns exceptions into an exit code with a one-line message on stderr.
int guarded(const std::function<int()>& body);

/// Parses `argv` against the subcommands `register_commands` adds and runs the one chosen: its exit
/// code, 2 on bad usage, 130 when a signal stopped it.
int run_cli(int argc, char** argv, const std::function<void(CLI::App&, Runner&)>& register_commands);

}  // namespace timerig::cli
