#include "reports/record_report.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/record/plot.hpp"
#include "reports/csv_export.hpp"
#include "reports/html.hpp"
#include "reports/svg_plot.hpp"

namespace timerig::reports {

namespace {

using nlohmann::json;

std::string str(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || j.at(key).is_null()) {
    return "";
  }
  const auto& v = j.at(key);
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string value_html(const json& v) {
  if (v.is_number()) {
    return escape(format_number(v.get<double>(), 6));
  }
  if (v.is_string()) {
    return escape(v.get<std::string>());
  }
  if (v.is_null()) {
    return "<span class=\"muted\">n/a</span>";
  }
  if (v.is_boolean()) {
    return v.get<bool>() ? "yes" : "no";
  }
  // A list of like records (stages, windows) reads best as a table of its own.
  if (v.is_array() && !v.empty() && v.front().is_object()) {
    std::vector<std::string> cols;
    for (const auto& [k, _] : v.front().items()) {
      cols.push_back(k);
    }
    std::string t = "<table><tr>";
    for (const auto& c : cols) {
      t += "<th>" + escape(c) + "</th>";
    }
    t += "</tr>";
    for (const auto& row : v) {
      t += "<tr>";
      for (const auto& c : cols) {
        t += "<td>" + (row.is_object() && row.contains(c) ? value_html(row.at(c)) : std::string{}) + "</td>";
      }
      t += "</tr>";
    }
    return t + "</table>";
  }
  // A list of plain values reads as a list (a long one shortened, the CSV and the record hold all).
  if (v.is_array()) {
    constexpr std::size_t kShown = 12;
    std::string out;
    for (std::size_t i = 0; i < v.size() && i < kShown; ++i) {
      out += (i == 0 ? "" : ", ") + value_html(v[i]);
    }
    if (v.size() > kShown) {
      out += fmt::format(", … <span class=\"muted\">({} in all)</span>", v.size());
    }
    return v.empty() ? "<span class=\"muted\">none</span>" : out;
  }
  // An object reads as a table of its own keys and values, nested as deep as the record is.
  std::string t = "<table class=\"nested\">";
  for (const auto& [k, item] : v.items()) {
    t += "<tr><th>" + escape(k) + "</th><td>" + value_html(item) + "</td></tr>";
  }
  return t + "</table>";
}

std::string outcome_badge(const std::string& outcome) {
  return fmt::format(R"(<span class="badge {0}">{1}</span>)", safe_id(outcome), escape(outcome));
}

std::string measurements_table(const json& ms) {
  if (!ms.is_array() || ms.empty()) {
    return "<p class=\"muted\">No measurements.</p>";
  }
  std::string out =
      "<table id=\"measurements\"><tr><th>measurement</th><th>value</th><th>uncertainty</th><th>unit</th>"
      "<th>low limit</th><th>high limit</th><th>outcome</th><th>description</th></tr>\n";
  for (const auto& m : ms) {
    const json limits = m.value("limits", json::object());
    const std::string outcome = str(m, "outcome");
    std::string unc;
    if (m.contains("uncertainty")) {
      unc = "± " + format_number(m.at("uncertainty").get<double>()) + " <span class=\"muted\">(" +
            escape(m.value("uncertainty_kind", std::string{"1sigma"})) + ")</span>";
    }
    out += fmt::format(
        "<tr class=\"{}\"><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td><td "
        "class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>\n",
        safe_id(outcome), escape(str(m, "name")), m.contains("value") ? value_html(m.at("value")) : "", unc,
        escape(str(m, "unit")), limits.contains("low") ? format_number(limits.at("low").get<double>()) : "",
        limits.contains("high") ? format_number(limits.at("high").get<double>()) : "", escape(outcome),
        escape(str(m, "description")));
  }
  return out + "</table>\n";
}

std::string calibration_table(const json& values) {
  std::string out =
      "<table id=\"calibration\"><tr><th>kind</th><th>key</th><th>quantity</th><th>value</th><th>uncertainty "
      "(1σ)</th><th>95 % CI</th><th>unit</th></tr>\n";
  for (const auto& v : values) {
    std::string ci;
    if (v.contains("ci95_low") && v.contains("ci95_high")) {
      ci = "[" + format_number(v.at("ci95_low").get<double>()) + ", " + format_number(v.at("ci95_high").get<double>()) +
           "]";
    }
    out += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td>"
        "<td>{}</td></tr>\n",
        escape(str(v, "kind")), escape(str(v, "key")), escape(str(v, "quantity")), value_html(v.value("value", json())),
        v.contains("uncertainty") ? format_number(v.at("uncertainty").get<double>()) : "", ci, escape(str(v, "unit")));
  }
  return out + "</table>\n";
}

std::string results_section(const json& results) {
  if (!results.is_object() || results.empty()) {
    return "<p class=\"muted\">No procedure-specific results.</p>";
  }
  std::string out = "<table id=\"results\"><tr><th>result</th><th>value</th></tr>\n";
  for (const auto& [key, value] : results.items()) {
    if (key == "calibration") {
      continue;
    }
    out += fmt::format("<tr><td>{}</td><td>{}</td></tr>\n", escape(key), value_html(value));
  }
  out += "</table>\n";
  if (results.contains("calibration") && results.at("calibration").is_array()) {
    out += "<h3>Calibration values</h3>\n" + calibration_table(results.at("calibration"));
  }
  return out;
}

std::string phases_table(const json& phases) {
  if (!phases.is_array() || phases.empty()) {
    return "<p class=\"muted\">No phases.</p>";
  }
  std::string out =
      "<table id=\"phases\"><tr><th>phase</th><th>status</th><th>start (s)</th><th>end (s)</th><th>message</th></tr>\n";
  for (const auto& p : phases) {
    const std::string status = str(p, "status");
    out += fmt::format(
        "<tr class=\"{}\"><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>\n",
        status == "ok" ? "pass" : safe_id(status), escape(str(p, "name")), escape(status),
        format_number(p.value("started_s", 0.0), 6), format_number(p.value("ended_s", 0.0), 6),
        escape(str(p, "message")));
  }
  return out + "</table>\n";
}

std::string provenance_table(const json& r) {
  std::vector<std::pair<std::string, std::string>> rows = {
      {"record id", str(r, "record_id")},
      {"procedure",
       str(r.value("procedure", json::object()), "name") + " " + str(r.value("procedure", json::object()), "version")},
      {"bench", str(r.value("bench", json::object()), "name")},
      {"bench file", str(r.value("bench", json::object()), "file")},
      {"subject", str(r.value("subject", json::object()), "kind") + ": " +
                      str(r.value("subject", json::object()), "model") + " / " +
                      str(r.value("subject", json::object()), "unit")},
      {"rig serial", str(r.value("rig", json::object()), "serial")},
      {"rig firmware", str(r.value("rig", json::object()), "firmware_version")},
      {"conditions", str(r, "conditions")},
      {"software version", str(r, "software_version")},
      {"simulated", r.value("simulated", false) ? "yes" : "no"},
      {"seed", str(r, "seed")},
      {"started (UTC)", str(r, "started_utc")},
      {"ended (UTC)", str(r, "ended_utc")},
      {"partial", r.value("partial", false) ? "yes: only part of the data is here" : "no"},
  };
  const json backends = r.value("backends", json::object());
  for (const auto& [kind, backend] : backends.items()) {
    rows.emplace_back("backend: " + kind, backend.is_string() ? backend.get<std::string>() : backend.dump());
  }
  std::string out = "<table id=\"provenance\">\n";
  for (const auto& [k, v] : rows) {
    out += fmt::format("<tr><th>{}</th><td>{}</td></tr>\n", escape(k), escape(v));
  }
  return out + "</table>\n";
}

std::string figures(const json& plots) {
  std::string out;
  std::size_t i = 0;
  for (const auto& plot : plots) {
    const std::string where = fmt::format("raw.plots[{}]", i++);
    try {
      out += "<figure>" + render_plot_svg(plot) + "<figcaption>" + escape(plot.value("title", std::string{})) +
             "</figcaption></figure>\n";
    } catch (const BadInput& e) {
      // One malformed view must not hide the rest of the record: say what is wrong in its place.
      out += "<p class=\"fail\">" + escape(where + ": " + e.what()) + "</p>\n";
    }
  }
  return out;
}

double iso_to_epoch_s(const std::string& iso) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double s = 0;
  if (std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%lf", &y, &mo, &d, &h, &mi, &s) != 6) {
    return 0;
  }
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  return static_cast<double>(timegm(&tm)) + s;
}

}  // namespace

nlohmann::json load_record(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw BadInput(fmt::format("{}: cannot read the record file", path));
  }
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw BadInput(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
  if (!j.is_object() || !j.contains("procedure") || !j.contains("record_id") || !j.contains("measurements")) {
    throw BadInput(fmt::format("{}: not a timerig record (expected procedure, record_id, measurements)", path));
  }
  return j;
}

std::string render_record_html(const nlohmann::json& record, const ReportExtras& extras) {
  const json proc = record.value("procedure", json::object());
  const std::string title = fmt::format("{} — {}", str(proc, "name"), str(record, "record_id").substr(0, 8));
  std::string body;
  if (!extras.index_href.empty()) {
    body += fmt::format("<p><a href=\"{}\">← all reports</a></p>\n", escape(extras.index_href));
  }
  body += fmt::format("<h1>{}</h1>\n<p>Outcome {} &nbsp; {} on bench <b>{}</b>, conditions <b>{}</b>, started {}</p>\n",
                      escape(str(proc, "name")), outcome_badge(str(record, "outcome")),
                      escape(str(record.value("subject", json::object()), "model")),
                      escape(str(record.value("bench", json::object()), "name")), escape(str(record, "conditions")),
                      escape(str(record, "started_utc")));
  if (record.contains("error")) {
    body += "<p class=\"fail\">Error: " + escape(str(record, "error")) + "</p>\n";
  }
  if (record.value("partial", false)) {
    body += "<p class=\"marginal\">Partial record: a device was lost or a phase aborted.</p>\n";
  }
  body += "<h2>Measurements</h2>\n" + measurements_table(record.value("measurements", json::array()));
  const json plots = record.value("raw", json::object()).value("plots", json::array());
  if (!plots.empty() || !extras.plots.empty()) {
    body += "<h2>Plots</h2>\n" + figures(plots) + figures(extras.plots);
    if (!extras.csv_name.empty()) {
      body += fmt::format("<p>Every plotted series: <a href=\"{0}\">{0}</a></p>\n", escape(extras.csv_name));
    }
  }
  body += "<h2>Results</h2>\n" + results_section(record.value("results", json::object()));
  const json notes = record.value("notes", json::array());
  body += "<h2>Notes</h2>\n";
  if (notes.empty()) {
    body += "<p class=\"muted\">No notes.</p>\n";
  } else {
    body += "<ul id=\"notes\">\n";
    for (const auto& n : notes) {
      body += "<li>" + escape(n.is_string() ? n.get<std::string>() : n.dump()) + "</li>\n";
    }
    body += "</ul>\n";
  }
  body += "<h2>Phases</h2>\n" + phases_table(record.value("phases", json::array()));
  body += "<h2>Provenance</h2>\n" + provenance_table(record);
  return page(title, body);
}

ReportFiles write_record_report(const nlohmann::json& record, const std::string& dir, const std::string& stem,
                                ReportExtras extras) {
  std::filesystem::create_directories(dir);
  ReportFiles files{(std::filesystem::path(dir) / (stem + ".html")).string(),
                    (std::filesystem::path(dir) / (stem + ".csv")).string()};
  json all = record.value("raw", json::object()).value("plots", json::array());
  for (const auto& p : extras.plots) {
    all.push_back(p);
  }
  extras.csv_name = stem + ".csv";
  {
    std::ofstream csv(files.csv);
    csv << plots_csv(all);
    if (!csv) {
      throw std::filesystem::filesystem_error("cannot write", files.csv, std::make_error_code(std::errc::io_error));
    }
  }
  std::ofstream html(files.html);
  html << render_record_html(record, extras);
  if (!html) {
    throw std::filesystem::filesystem_error("cannot write", files.html, std::make_error_code(std::errc::io_error));
  }
  return files;
}

ReportFiles write_report_beside(const std::string& record_path) {
  const std::filesystem::path p(record_path);
  const std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
  return write_record_report(load_record(record_path), dir, p.stem().string());
}

nlohmann::json history_plots(const std::vector<nlohmann::json>& records, std::size_t min_points) {
  struct Point {
    double t;
    double value;
    std::optional<double> sigma;  ///< none: stored without an uncertainty
    std::string unit;
  };
  std::map<std::pair<std::string, std::string>, std::vector<Point>> by_key;
  for (const auto& r : records) {
    const double t = iso_to_epoch_s(str(r, "started_utc"));
    const json cal = r.value("results", json::object()).value("calibration", json::array());
    for (const auto& v : cal) {
      if (!v.contains("value") || !v.at("value").is_number()) {
        continue;
      }
      by_key[{str(v, "key"), str(v, "quantity")}].push_back(
          {t, v.at("value").get<double>(),
           v.contains("uncertainty") && v.at("uncertainty").is_number()
               ? std::optional<double>(v.at("uncertainty").get<double>())
               : std::nullopt,
           str(v, "unit")});
    }
  }
  json plots = json::array();
  for (auto& [key, points] : by_key) {
    if (points.size() < min_points) {
      continue;
    }
    std::stable_sort(points.begin(), points.end(), [](const Point& a, const Point& b) { return a.t < b.t; });
    // The time axis in a unit that fits the span; records that all started at one instant (the
    // simulated ones share an epoch) are told apart by their order instead of by a span of zero.
    const double span_s = points.back().t - points.front().t;
    const bool by_order = !(span_s > 0);
    const double unit_s = span_s >= 2 * 86400.0 ? 86400.0 : span_s >= 2 * 3600.0 ? 3600.0 : 60.0;
    const std::string x_label = by_order            ? "record (in order; all started at the same time)"
                                : unit_s == 86400.0 ? "days since first record"
                                : unit_s == 3600.0  ? "hours since first record"
                                                    : "minutes since first record";
    // The 1-sigma band only where every value has one: a value stored without an uncertainty is
    // not one known exactly, and a band pinched to zero there would say it is.
    const bool banded = std::all_of(points.begin(), points.end(), [](const Point& p) { return p.sigma.has_value(); });
    record::Series series{.label = banded ? key.second + " ± 1σ" : key.second,
                          .style = points.size() > 1 ? "line" : "points"};
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto& p = points[i];
      series.point(by_order ? static_cast<double>(i + 1) : (p.t - points.front().t) / unit_s, p.value);
      if (banded) {
        series.lower.push_back(p.value - *p.sigma);
        series.upper.push_back(p.value + *p.sigma);
      }
    }
    plots.push_back(record::Plot(safe_id("history-" + key.first + "-" + key.second),
                                 fmt::format("History of {} for {}", key.second, key.first), record::Plot::Kind::line,
                                 x_label, fmt::format("{} ({})", key.second, points.front().unit))
                        .add(std::move(series))
                        .to_json());
  }
  return plots;
}

}  // namespace timerig::reports
