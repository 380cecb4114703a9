// `timerig camera-latency`: LED-flash timing of the bench's camera.

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "procedures/camera_latency/camera_latency.hpp"

namespace timerig::cli {

void register_camera_latency(CLI::App& app, Runner& run) {
  struct Options {
    SessionOptions session;
    int flashes = 0;
  };
  auto options = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "camera-latency",
      "Flash the LED into the camera: shutter, exposure, line time, stamp->t_measure, t_measure->arrival histogram");
  add_session_options(*sub, options->session);
  sub->add_option("--flashes", options->flashes, "Short flashes at random phase (default 500)")
      ->check(CLI::Range(10, 1000000));
  sub->callback([options, &run] {
    run = [options] {
      auto session = open_session(options->session);
      namespace cl = procedures::camera_latency;
      const auto record = cl::run(*session, cl::options_from_bench(session->bench(), options->flashes));
      write_outputs(record, *session);
      const auto& r = record.results();
      const auto j = record.to_json();
      if (j.contains("error")) {
        fmt::print(stderr, "error: {}\n", j["error"].get<std::string>());
      } else if (!session->quiet() && !record.partial()) {
        const auto& line_time = r["line_time_us"]["value"];
        fmt::print(
            "shutter {}, exposure {:.1f} us, line time {}, stamp->t_measure {:.1f} us, "
            "t_measure->arrival p50 {:.1f} us p99 {:.1f} us\n",
            r["shutter"].get<std::string>(), r["exposure_us"]["value"].get<double>(),
            line_time.is_null() ? std::string("none") : fmt::format("{:.3f} us", line_time.get<double>()),
            r["stamp_to_measure_us"]["value"].get<double>(), r["measure_to_arrival_us"]["p50"].get<double>(),
            r["measure_to_arrival_us"]["p99"].get<double>());
      }
      return exit_code_for(record);
    };
  });
}

}  // namespace timerig::cli
