// `timerig report RECORD.json... [--out DIR]`: renders records into self-contained HTML pages (with
// the CSV of their plots beside them) and, for several records, an index page linking them.

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "cli/cli_common.hpp"
#include "cli/commands.hpp"
#include "reports/html.hpp"
#include "reports/index_page.hpp"
#include "reports/record_report.hpp"

namespace timerig::cli {

namespace {
namespace fs = std::filesystem;

/// The history views that concern one record: those of the calibration keys it holds.
nlohmann::json history_for(const nlohmann::json& record, const nlohmann::json& all_history) {
  nlohmann::json mine = nlohmann::json::array();
  const auto cal = record.value("results", nlohmann::json::object()).value("calibration", nlohmann::json::array());
  for (const auto& plot : all_history) {
    for (const auto& v : cal) {
      const auto id =
          reports::safe_id("history-" + v.value("key", std::string{}) + "-" + v.value("quantity", std::string{}));
      if (plot.value("id", std::string{}) == id) {
        mine.push_back(plot);
        break;
      }
    }
  }
  return mine;
}
}  // namespace

void register_report(CLI::App& app, Runner& run) {
  struct Options {
    std::vector<std::string> records;
    std::string out;
    std::string title = "timerig reports";
  };
  auto options = std::make_shared<Options>();
  auto* sub = app.add_subcommand("report", "Render records into HTML pages with SVG plots, CSV, and an index");
  sub->add_option("records", options->records, "Record files (JSON)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", options->out, "Directory for the pages (default: beside each record)");
  sub->add_option("--title", options->title, "Title of the index page")->capture_default_str();
  sub->callback([options, &run] {
    run = [options] {
      return guarded([&] {
        std::vector<nlohmann::json> records;
        for (const auto& path : options->records) {
          records.push_back(reports::load_record(path));
        }
        const auto history = reports::history_plots(records);
        const fs::path index_dir =
            options->out.empty() ? fs::path(options->records.front()).parent_path() : fs::path(options->out);
        const bool with_index = records.size() > 1;
        std::vector<reports::IndexEntry> entries;
        for (std::size_t i = 0; i < records.size(); ++i) {
          const fs::path src(options->records[i]);
          const fs::path dir = options->out.empty() ? src.parent_path() : fs::path(options->out);
          reports::ReportExtras extras;
          extras.plots = history_for(records[i], history);
          if (with_index) {
            extras.index_href = fs::relative(index_dir / "index.html", dir.empty() ? "." : dir).generic_string();
          }
          const auto files =
              reports::write_record_report(records[i], dir.empty() ? "." : dir.string(), src.stem().string(), extras);
          if (!verbosity().quiet) {
            fmt::print("report: {}\n", files.html);
          }
          entries.push_back(
              {records[i], fs::relative(files.html, index_dir.empty() ? "." : index_dir).generic_string()});
        }
        if (with_index) {
          const fs::path index = (index_dir.empty() ? fs::path(".") : index_dir) / "index.html";
          std::ofstream out(index);
          out << reports::render_index_html(options->title, entries, history);
          if (!out) {
            throw fs::filesystem_error("cannot write", index, std::make_error_code(std::errc::io_error));
          }
          fmt::print("index: {}\n", index.string());
        }
        return 0;
      });
    };
  });
}

}  // namespace timerig::cli
