// timerig-bench: every timerig command, with every device backend linked. `timerig` hands it every
// command but `db`, which timerig-db runs (front_main.cpp says why). See README.md.

#include "cli/cli_app.hpp"
#include "cli_registry.hpp"

int main(int argc, char** argv) { return timerig::cli::run_cli(argc, argv, timerig::cli::register_all_commands); }
