#include "reports/fleet_page.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "reports/html.hpp"
#include "reports/record_report.hpp"
#include "reports/svg_plot.hpp"

namespace timerig::reports {

namespace {

namespace fs = std::filesystem;
using calibration::DriftFlag;
using calibration::StoredValue;
using calibration::UnitSummary;

/// The value's 95 % interval: the stored one, else ±1.96 sigma, else none.
struct Interval {
  double low = 0;
  double high = 0;
  bool from_sigma = false;
};
std::optional<Interval> interval(const calibration::CalibrationValue& v) {
  if (v.ci95_low && v.ci95_high) {
    return Interval{*v.ci95_low, *v.ci95_high, false};
  }
  if (v.uncertainty) {
    return Interval{v.value - 1.96 * *v.uncertainty, v.value + 1.96 * *v.uncertainty, true};
  }
  return std::nullopt;
}

std::string value_html(const calibration::CalibrationValue& v) {
  std::string out = fmt::format("{} {}", format_number(v.value, 6), escape(v.unit));
  if (const auto i = interval(v)) {
    out += fmt::format(" <span class=\"muted\">[{}, {}]{}</span>", format_number(i->low, 5), format_number(i->high, 5),
                       i->from_sigma ? " (±1.96σ)" : "");
  }
  return out;
}

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path);
  if (!out || !(out << text)) {
    throw DeviceError(fmt::format("cannot write {}", path.string()));
  }
}

class FleetWriter {
 public:
  FleetWriter(calibration::Store& store, fs::path dir, std::string title, const calibration::DriftTolerance& tolerance)
      : store_(store), dir_(std::move(dir)), title_(std::move(title)), flags_(store.drift(tolerance)) {
    for (const auto& f : flags_) {
      flagged_[f.key].push_back(&f);
    }
  }

  FleetReportFiles write() {
    FleetReportFiles files;
    const auto units = store_.units();
    for (const auto& u : units) {
      unit_page_[u.key] = unique_name("units", safe_id(u.key));
    }
    std::vector<calibration::UnitCalibration> latest;
    for (const auto& u : units) {
      latest.push_back(store_.show(u.key));
    }
    // The pages name the records they link; those records' reports are written after them.
    const std::string index = index_page(latest);
    for (const auto& c : latest) {
      files.unit_pages.push_back((dir_ / unit_page_[c.unit.key]).string());
      write_file(files.unit_pages.back(), unit_page(c, store_.history(c.unit.key)));
    }
    for (const auto& [id, name] : record_page_) {
      const auto record = store_.record_json(id);
      const fs::path stem = fs::path(name).stem();
      reports::ReportExtras extras;
      extras.index_href = "../index.html";
      files.record_pages.push_back(
          write_record_report(record, (dir_ / "records").string(), stem.string(), extras).html);
    }
    files.index = (dir_ / "index.html").string();
    write_file(files.index, index);
    return files;
  }

 private:
  std::string unique_name(const std::string& folder, const std::string& stem) {
    std::string name = folder + "/" + stem + ".html";
    for (int n = 2; !taken_.insert(name).second; ++n) {
      name = fmt::format("{}/{}-{}.html", folder, stem, n);
    }
    return name;
  }

  /// The page of a record, relative to the output folder (written after the units are).
  std::string record_href(const calibration::RecordProvenance& p) {
    auto it = record_page_.find(p.record_id);
    if (it == record_page_.end()) {
      it = record_page_
               .emplace(p.record_id, unique_name("records", safe_id(p.procedure) + "-" + p.record_id.substr(0, 8)))
               .first;
    }
    return it->second;
  }

  std::string record_link(const calibration::RecordProvenance& p, const std::string& from_folder) {
    return fmt::format("<a href=\"{}{}\">{}</a>", from_folder.empty() ? "" : "../", escape(record_href(p)),
                       escape(p.record_id.substr(0, 8)));
  }

  std::string flag_cell(const std::string& key) const {
    const auto it = flagged_.find(key);
    if (it == flagged_.end()) {
      return "<td class=\"pass\">no</td>";
    }
    std::vector<std::string> why;
    for (const auto* f : it->second) {
      why.push_back(fmt::format("{} {:+.1f}% vs {}", escape(f->quantity), 100.0 * f->relative, escape(f->against)));
    }
    return fmt::format("<td class=\"fail\">{}</td>", fmt::join(why, "<br>"));
  }

  std::string index_page(const std::vector<calibration::UnitCalibration>& all) {
    std::string body = fmt::format("<h1>{}</h1>\n", escape(title_));
    body += fmt::format(
        "<p class=\"muted\">{} store, {} record(s), {} unit(s) and sensor model(s), {} flagged by drift "
        "(schema {})</p>\n",
        escape(store_.backend()), store_.record_count(), all.size(), flagged_.size(), store_.schema_version());
    body += "<h2>Flagged by drift</h2>\n";
    if (flags_.empty()) {
      body += "<p id=\"drift\">No unit moved beyond the drift tolerance.</p>\n";
    } else {
      body +=
          "<table id=\"drift\"><tr><th>unit</th><th>quantity</th><th>value</th><th>against</th><th>reference</th>"
          "<th>change</th><th>sigmas</th><th>record</th></tr>\n";
      for (const auto& f : flags_) {
        calibration::RecordProvenance p;
        p.record_id = f.record_id;
        p.procedure = procedure_of(f.record_id, all);
        body += fmt::format(
            "<tr class=\"fail\"><td><a href=\"{}\">{}</a></td><td>{}</td><td class=\"num\">{} {}</td><td>{}</td>"
            "<td class=\"num\">{}</td><td class=\"num\">{:+.1f}%</td><td class=\"num\">{}</td><td>{}</td></tr>\n",
            escape(unit_page_[f.key]), escape(f.key), escape(f.quantity), format_number(f.value, 6), escape(f.unit),
            escape(f.against), format_number(f.reference, 6), 100.0 * f.relative,
            f.sigmas ? format_number(*f.sigmas, 3) : "", record_link(p, ""));
      }
      body += "</table>\n";
    }
    for (const auto& [kind, heading] : {std::pair{"actuator_unit", "Actuator units"},
                                        std::pair{"sensor_model", "Sensor models"}, std::pair{"rig_unit", "Rigs"}}) {
      std::string rows;
      for (const auto& c : all) {
        if (c.unit.kind != kind) {
          continue;
        }
        const auto& u = c.unit;
        std::string values;
        for (const auto& s : c.latest) {
          values +=
              fmt::format("{}: {} ({} on {}, rig {})<br>", escape(s.value.quantity), value_html(s.value),
                          record_link(s.provenance, ""), escape(s.provenance.bench), escape(s.provenance.rig_serial));
        }
        rows += fmt::format(
            "<tr><td style=\"white-space:nowrap\"><a href=\"{}\">{}</a></td><td>{}</td><td>{}</td><td>{}</td><td "
            "class=\"num\">{}</td>"
            "<td>{}</td><td>{}</td>{}</tr>\n",
            escape(unit_page_[u.key]), escape(u.key), escape(u.model), escape(u.airframe), escape(u.position),
            u.commissionings, escape(u.latest_utc), values, flag_cell(u.key));
      }
      if (rows.empty()) {
        continue;
      }
      body += fmt::format(
          "<h2>{}</h2>\n<table id=\"fleet-{}\" class=\"fleet\"><tr><th>key</th><th>model</th><th>airframe</th>"
          "<th>position</th><th>commissionings</th><th>latest (UTC)</th><th>latest values, 95 % interval (record, "
          "bench, rig)</th><th>drift</th></tr>\n{}</table>\n",
          heading, safe_id(kind), rows);
    }
    return page(title_, body);
  }

  static std::string procedure_of(const std::string& record_id, const std::vector<calibration::UnitCalibration>& all) {
    for (const auto& c : all) {
      for (const auto& s : c.latest) {
        if (s.provenance.record_id == record_id) {
          return s.provenance.procedure;
        }
      }
    }
    return "record";
  }

  std::string unit_page(const calibration::UnitCalibration& c, const std::vector<calibration::Commissioning>& history) {
    const auto& u = c.unit;
    std::string body = fmt::format("<p><a href=\"../index.html\">fleet</a></p>\n<h1>{}</h1>\n", escape(u.key));
    body += fmt::format("<p>{}{}{}{}, {} commissioning(s), latest {}</p>\n", escape(u.kind),
                        u.model.empty() ? "" : ", model " + escape(u.model),
                        u.airframe.empty() ? "" : " on " + escape(u.airframe),
                        u.position.empty() ? "" : " at " + escape(u.position), u.commissionings, escape(u.latest_utc));
    body +=
        "<h2>Latest values</h2>\n<table id=\"latest\"><tr><th>quantity</th><th>value, 95 % interval</th>"
        "<th>1σ</th><th>record</th><th>procedure</th><th>bench</th><th>rig</th><th>started (UTC)</th></tr>\n";
    for (const auto& s : c.latest) {
      const auto& p = s.provenance;
      body += fmt::format(
          "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td><td>{}</td>"
          "<td>{}</td><td>{}</td></tr>\n",
          escape(s.value.quantity), value_html(s.value),
          s.value.uncertainty ? format_number(*s.value.uncertainty, 3) : "", record_link(p, "units"),
          escape(p.procedure), escape(p.bench), escape(p.rig_serial), escape(p.started_utc));
    }
    body += "</table>\n";
    if (const auto it = flagged_.find(u.key); it != flagged_.end()) {
      body += "<h2>Flagged by drift</h2>\n<ul id=\"drift\">\n";
      for (const auto* f : it->second) {
        body += fmt::format("<li class=\"fail\">{} {} {}: {:+.1f}% vs {} {}</li>\n", escape(f->quantity),
                            format_number(f->value, 6), escape(f->unit), 100.0 * f->relative, escape(f->against),
                            format_number(f->reference, 6));
      }
      body += "</ul>\n";
    }
    body += "<h2>History</h2>\n";
    // Per quantity: value and 95 % band over the commissionings' start times.
    std::map<std::string,
             std::vector<std::pair<const calibration::Commissioning*, const calibration::Commissioning::Change*>>>
        series;
    std::vector<std::string> order;
    for (const auto& h : history) {
      for (const auto& ch : h.values) {
        if (series.count(ch.value.quantity) == 0) {
          order.push_back(ch.value.quantity);
        }
        series[ch.value.quantity].emplace_back(&h, &ch);
      }
    }
    for (const auto& quantity : order) {
      const auto& points = series[quantity];
      if (points.size() < 2) {
        body += fmt::format("<p class=\"muted\">{}: one commissioning, nothing to plot yet.</p>\n", escape(quantity));
        continue;
      }
      nlohmann::json x = nlohmann::json::array(), y = nlohmann::json::array();
      nlohmann::json lo = nlohmann::json::array(), hi = nlohmann::json::array();
      for (const auto& [h, ch] : points) {
        x.push_back(static_cast<double>(x.size() + 1));
        y.push_back(ch->value.value);
        const auto i = interval(ch->value);
        lo.push_back(i ? i->low : ch->value.value);
        hi.push_back(i ? i->high : ch->value.value);
      }
      const nlohmann::json plot = {
          {"id", safe_id("history-" + quantity)},
          {"title", fmt::format("{} of {} across commissionings", quantity, u.key)},
          {"kind", "line"},
          {"x_label",
           fmt::format("commissioning (1: {}, {}: {})", points.front().first->provenance.started_utc.substr(0, 10),
                       points.size(), points.back().first->provenance.started_utc.substr(0, 10))},
          {"y_label", fmt::format("{} ({})", quantity, points.front().second->value.unit)},
          {"series", nlohmann::json::array({{{"label", quantity + ", 95 % interval"},
                                             {"x", x},
                                             {"y", y},
                                             {"lower", lo},
                                             {"upper", hi},
                                             {"style", "line"}}})}};
      body += "<figure>" + render_plot_svg(plot) + "</figure>\n";
    }
    body +=
        "<table id=\"history\"><tr><th>record</th><th>started (UTC)</th><th>bench</th><th>rig</th>"
        "<th>values (change from the previous)</th></tr>\n";
    for (const auto& h : history) {
      std::string values;
      for (const auto& ch : h.values) {
        values += fmt::format("{}: {}{}<br>", escape(ch.value.quantity), value_html(ch.value),
                              ch.relative ? fmt::format(" ({:+.1f}%)", 100.0 * *ch.relative) : "");
      }
      body += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                          record_link(h.provenance, "units"), escape(h.provenance.started_utc),
                          escape(h.provenance.bench), escape(h.provenance.rig_serial), values);
    }
    body += "</table>\n";
    return page(u.key + " — " + title_, body);
  }

  calibration::Store& store_;
  fs::path dir_;
  std::string title_;
  std::vector<DriftFlag> flags_;
  std::map<std::string, std::vector<const DriftFlag*>> flagged_;
  std::map<std::string, std::string> unit_page_;    // key -> units/<name>.html
  std::map<std::string, std::string> record_page_;  // record id -> records/<name>.html
  std::set<std::string> taken_;
};

}  // namespace

FleetReportFiles write_fleet_report(calibration::Store& store, const std::string& dir, const std::string& title,
                                    const calibration::DriftTolerance& tolerance) {
  return FleetWriter(store, dir, title, tolerance).write();
}

}  // namespace timerig::reports
