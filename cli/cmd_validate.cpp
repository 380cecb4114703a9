// `timerig validate`: checks bench and airframe files (every device section by its backend's own
// checks) without opening a device.

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "core/config/airframe.hpp"
#include "core/config/bench.hpp"
#include "procedures/conditions/load_generators.hpp"
#include "session/session.hpp"

namespace timerig::cli {

void register_validate(CLI::App& app, Runner& run) {
  struct Options {
    std::vector<std::string> benches;
    std::vector<std::string> airframes;
  };
  auto options = std::make_shared<Options>();
  auto* sub = app.add_subcommand("validate", "Check bench and airframe files (exit 2 with file:line:key on error)");
  sub->add_option("--bench", options->benches, "Bench file(s)");
  sub->add_option("--airframe", options->airframes, "Airframe file(s)");
  sub->callback([options, &run] {
    run = [options] {
      for (const auto& path : options->benches) {
        const auto bench = config::Bench::load(path);
        // Every device section through its backend's own checks, and the load generators: nothing
        // is opened.
        Session::check_devices(bench);
        (void)procedures::conditions::parse_load(bench);
        fmt::print("{}: bench '{}' with {} device(s)\n", path, bench.name(), bench.devices().size());
      }
      for (const auto& path : options->airframes) {
        const auto airframe = config::Airframe::load(path);
        fmt::print("{}: airframe '{}' with {} motor(s)\n", path, airframe.name(), airframe.motors().size());
      }
      return 0;
    };
  });
}

}  // namespace timerig::cli
