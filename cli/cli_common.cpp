#include "cli/cli_common.hpp"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/errors.hpp"
#include "reports/record_report.hpp"

namespace timerig::cli {

void add_session_options(CLI::App& sub, SessionOptions& options, bool bench_required) {
  auto* bench = sub.add_option("--bench", options.bench_path, "Bench description (YAML)");
  if (bench_required) {
    bench->required();
  }
  sub.add_option("--out", options.out_dir, "Directory for records and reports")->capture_default_str();
  sub.add_option("--seed", options.seed, "Seed of the simulated world (default: the bench's, else 1)");
  sub.add_option("--conditions", options.conditions, "Test conditions: cold, loaded, endurance or live")
      ->capture_default_str();
}

std::unique_ptr<Session> open_session(SessionOptions options) {
  options.verbose = options.verbose || verbosity().verbose;
  options.quiet = options.quiet || verbosity().quiet;
  return std::make_unique<Session>(std::move(options));
}

Duration parse_duration(const std::string& text, const std::string& flag) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw BadInput(fmt::format("{}: got \"{}\", expected a duration such as 600s, 10m, 250ms", flag, text));
  }
  const std::string unit = text.substr(used);
  double scale = 0.0;
  if (unit.empty() || unit == "s") {
    scale = 1.0;
  } else if (unit == "ms") {
    scale = 1e-3;
  } else if (unit == "us") {
    scale = 1e-6;
  } else if (unit == "m" || unit == "min") {
    scale = 60.0;
  } else if (unit == "h") {
    scale = 3600.0;
  }
  if (scale == 0.0 || !std::isfinite(value) || value < 0) {
    throw BadInput(
        fmt::format("{}: got \"{}\", expected a non-negative duration such as 600s, 10m, 250ms", flag, text));
  }
  return from_seconds(value * scale);
}

namespace {
/// Writes the record (to `out_dir`, or to the .json path it names) and its report beside it.
std::pair<std::string, std::string> write_record_and_report(const record::Record& record, const std::string& out) {
  const std::string path = record.write(out);
  const std::filesystem::path p(path);
  const std::string dir = p.parent_path().empty() ? std::string(".") : p.parent_path().string();
  return {path, reports::write_record_report(record.to_json(), dir, p.stem().string()).html};
}
}  // namespace

void rewrite_record_files(const record::Record& record, const std::string& record_path) {
  (void)write_record_and_report(record, record_path);
}

std::string write_record_files(const record::Record& record, const std::string& out_dir, bool quiet) {
  const auto [path, report] = write_record_and_report(record, out_dir);
  if (!quiet) {
    fmt::print("record: {}\nreport: {}\n", path, report);
  }
  // Said even when quiet: a record that ended early must not pass for a complete one, and a phase
  // that failed says why where the operator looks.
  for (const auto& phase : record.phases()) {
    if (phase.status != "ok" && phase.status != "skipped" && !phase.message.empty()) {
      fmt::print(stderr, "{}: phase {}: {}\n", phase.status == "error" ? "error" : "aborted", phase.name,
                 phase.message);
    }
  }
  for (const auto& why : record.partial_reasons()) {
    fmt::print(stderr, "partial: {}\n", why);
  }
  return path;
}

std::string write_outputs(const record::Record& record, const Session& session) {
  return write_record_files(record, session.out_dir(), session.quiet());
}

int exit_code_for(const record::Record& r) {
  if (r.interrupted()) {
    return exit_code::interrupted;
  }
  switch (r.outcome()) {
    case record::RecordOutcome::pass:
    case record::RecordOutcome::characterized:
      return exit_code::ok;
    case record::RecordOutcome::fail:
      return exit_code::out_of_limits;
    case record::RecordOutcome::error:
    case record::RecordOutcome::aborted:
      return exit_code::device_failure;
  }
  return exit_code::device_failure;
}

}  // namespace timerig::cli
