// `timerig budget BUDGET.yaml`: composes an end-to-end latency budget from its stages by
// convolution, prints p50/p99/p99.9, the dominant stage, the standoff distance and whether the
// consumer's freshness budget closes (exit 1 when it does not, or when the p99 widened past a
// baseline's tolerance). The result is also a record (procedure "budget") with its HTML report.

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "reports/budget.hpp"
#include "timerig_version.hpp"

namespace timerig::cli {

void register_budget(CLI::App& app, Runner& run) {
  struct Options {
    std::string file;
    bool json = false;
    std::string baseline;
    double tolerance_pct = 5.0;
    std::string out = "out";
    std::size_t grid_bins = 20000;
  };
  auto options = std::make_shared<Options>();
  auto* sub = app.add_subcommand("budget", "Compose an end-to-end latency budget from stage distributions");
  sub->add_option("budget", options->file, "Budget file (YAML)")->required();
  sub->add_flag("--json", options->json, "Print the result as JSON");
  sub->add_option("--baseline", options->baseline, "A budget record to compare the p99 against");
  sub->add_option("--tolerance", options->tolerance_pct, "Allowed p99 widening against --baseline, in percent")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--out", options->out, "Directory for the budget record and its report")->capture_default_str();
  sub->add_option("--grid-bins", options->grid_bins, "Bins of the convolution grid")
      ->capture_default_str()
      ->check(CLI::Range(100, 1000000));
  sub->callback([options, &run] {
    run = [options] {
      return guarded([&] {
        const auto spec = reports::load_budget(options->file);
        const auto result = reports::compose(spec, options->grid_bins);
        std::optional<reports::BaselineCheck> baseline;
        if (!options->baseline.empty()) {
          baseline = reports::check_baseline(result, options->baseline, options->tolerance_pct);
        }
        record::Provenance p;
        p.bench_name = "none";
        p.bench_file = "";
        p.software_version = kSoftwareVersion;
        auto rec = reports::budget_record(spec, result, p, baseline);
        rec.set_times(SystemWallClock().utc_iso(), SystemWallClock().utc_iso());
        const bool quiet = verbosity().quiet || options->json;
        const std::string path = write_record_files(rec, options->out, quiet);
        if (options->json) {
          auto j = reports::budget_json(spec, result);
          if (baseline) {
            j["baseline_p99_ms"] = baseline->baseline_p99_ms;
            j["p99_widened_pct"] = baseline->widened_pct;
            j["baseline_ok"] = baseline->passed;
          }
          j["record"] = path;
          fmt::print("{}\n", j.dump(2));
        } else if (!verbosity().quiet) {
          fmt::print("{}", reports::budget_text(spec, result, baseline));
        }
        const bool ok = result.closes && (!baseline || baseline->passed);
        return ok ? exit_code::ok : exit_code::out_of_limits;
      });
    };
  });
}

}  // namespace timerig::cli
