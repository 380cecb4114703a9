// timerig-db: the `timerig db` commands, linking the calibration store and no device stack, so a
// query starts fast (`timerig` execs it for `db`; front_main.cpp says why). See README.md.

#include "cli/cli_app.hpp"

namespace timerig::cli {
void register_db(CLI::App& app, Runner& run);
}

int main(int argc, char** argv) { return timerig::cli::run_cli(argc, argv, timerig::cli::register_db); }
