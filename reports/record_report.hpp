#pragma once
// One record as one self-contained HTML page: outcome, measurements (units, limits, pass/fail/
// marginal), results, notes, phases, the full provenance, and an SVG figure for every view in
// `raw.plots`. The CSV of the plotted series is written beside the page.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace timerig::reports {

struct ReportFiles {
  std::string html;
  std::string csv;
};

/// Extra views drawn after the record's own (e.g. the per-unit history of its calibration values).
struct ReportExtras {
  nlohmann::json plots = nlohmann::json::array();
  std::string csv_name;    ///< link to the CSV beside the page, when written
  std::string index_href;  ///< link back to an index page, when there is one
};

std::string render_record_html(const nlohmann::json& record, const ReportExtras& extras = {});

/// Writes `<stem>.html` and `<stem>.csv` into `dir`, `stem` from the record's own file name
/// (`<procedure>-<id8>`). Returns both paths.
ReportFiles write_record_report(const nlohmann::json& record, const std::string& dir, const std::string& stem,
                                ReportExtras extras = {});

/// The report files of a record file written by Record::write: beside it, same stem.
ReportFiles write_report_beside(const std::string& record_path);

/// Reads a record file; malformed JSON or a file that is not a record raises BadInput naming it.
nlohmann::json load_record(const std::string& path);

/// History views of calibration values across records: one line plot (value ± uncertainty over
/// the records' start times) per key and quantity that appears in at least `min_points` records.
nlohmann::json history_plots(const std::vector<nlohmann::json>& records, std::size_t min_points = 2);

}  // namespace timerig::reports
