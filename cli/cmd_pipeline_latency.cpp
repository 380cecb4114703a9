// `timerig pipeline-latency`: the latency of the bench's mock pipeline under --conditions
// cold|loaded|endurance; writes the record and its report.

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "procedures/pipeline_latency/pipeline_latency.hpp"

namespace timerig::cli {

void register_pipeline_latency(CLI::App& app, Runner& run) {
  struct Options {
    SessionOptions session;
    std::string duration;
    std::optional<double> p99_limit_ms;
  };
  auto options = std::make_shared<Options>();
  auto* sub = app.add_subcommand("pipeline-latency", "Latency of the bench's mock pipeline under test conditions");
  add_session_options(*sub, options->session);
  sub->add_option("--duration", options->duration, "Run length (default 60s; 1h under endurance)");
  sub->add_option("--p99-limit-ms", options->p99_limit_ms, "Fail when the p99 exceeds this");
  sub->callback([options, &run] {
    run = [options] {
      return guarded([&] {
        auto session = open_session(options->session);
        procedures::pipeline_latency::PipelineLatencyOptions po;
        if (!options->duration.empty()) {
          po.duration = parse_duration(options->duration, "--duration");
        }
        po.p99_limit_ms = options->p99_limit_ms;
        const auto rec = procedures::pipeline_latency::run(*session, po);
        write_outputs(rec, *session);
        return exit_code_for(rec);
      });
    };
  });
}

}  // namespace timerig::cli
