#pragma once
// Each subcommand lives in cli/cmd_<name>.cpp and defines
//   void register_<name>(CLI::App& app, Runner& run);
// which adds the subcommand and, in its callback, sets `run` to the body to execute after parsing.
// The list of registrations is generated (build/generated/cli_registry.hpp).

#include <functional>

#include <CLI/CLI.hpp>

namespace timerig::cli {

/// A subcommand's body runs after parsing; it returns the process exit code.
using Runner = std::function<int()>;

}  // namespace timerig::cli
