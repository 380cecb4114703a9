#pragma once
// Each subcommand registers itself on the app; main() lists them in the order `--help` shows.

#include <CLI/CLI.hpp>

namespace timerig::cli {

/// A subcommand's body runs after parsing; it returns the process exit code.
using Runner = std::function<int()>;

void register_validate(CLI::App& app, Runner& run);
void register_demo(CLI::App& app, Runner& run);

}  // namespace timerig::cli
