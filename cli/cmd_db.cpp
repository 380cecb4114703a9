// `timerig db`: the calibration store. Queries (units, show, history, drift) print a table, or JSON
// with --json; import stores records; export writes simulator motor models, Kalibr-style camera
// timing, or everything as JSON/CSV.

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "calibration/exports.hpp"
#include "calibration/import_folder.hpp"
#include "calibration/sdf_patch.hpp"
#include "calibration/store.hpp"
#include "cli/cli_app.hpp"
#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "reports/fleet_page.hpp"

namespace timerig::cli {

namespace {

using namespace timerig::calibration;

struct DbOptions {
  std::string url;
  bool json = false;
  std::string key;
  std::vector<std::string> records;
  double tolerance = DriftTolerance{}.relative;
  double population_tolerance = DriftTolerance{}.population;
  std::size_t min_population = DriftTolerance{}.min_population;
  std::string format = "json";
  std::string airframe;
  std::string out;
  std::string model;
  bool allow_partial = false;
  std::string title = "timerig fleet";
};

std::unique_ptr<Store> open(const DbOptions& o) { return open_store(o.url.empty() ? default_store_url() : o.url); }

std::string short_id(const std::string& id) { return id.substr(0, 8); }

std::string describe(const StoredValue& s) {
  const auto& v = s.value;
  // Six significant digits for people; --json carries the full precision.
  std::string text = fmt::format("{:.6g} {}", v.value, v.unit);
  if (v.uncertainty) {
    text += fmt::format(" ± {:.3g}", *v.uncertainty);
  }
  if (v.ci95_low && v.ci95_high) {
    text += fmt::format(" (95% [{:.6g}, {:.6g}])", *v.ci95_low, *v.ci95_high);
  }
  return text;
}

std::string provenance_line(const RecordProvenance& p) {
  return fmt::format("record {} {} {} bench {} rig {} fw {} sw {} {}{} {}", short_id(p.record_id), p.procedure,
                     p.procedure_version, p.bench, p.rig_serial, p.rig_firmware, p.software_version, p.conditions,
                     p.simulated ? " simulated" : "", p.started_utc);
}

int print_units(const DbOptions& o) {
  const auto units = open(o)->units();
  if (o.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& u : units) {
      j.push_back(to_json(u));
    }
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("{:<14} {:<18} {:<14} {:<16} {:<12} {:>4} {}\n", "KIND", "KEY", "MODEL", "AIRFRAME", "POSITION", "RECS",
             "LATEST");
  for (const auto& u : units) {
    fmt::print("{:<14} {:<18} {:<14} {:<16} {:<12} {:>4} {}\n", u.kind, u.key, u.model, u.airframe, u.position,
               u.commissionings, u.latest_utc);
  }
  return 0;
}

int print_show(const DbOptions& o) {
  const auto c = open(o)->show(o.key);
  if (o.json) {
    fmt::print("{}\n", to_json(c).dump(2));
    return 0;
  }
  const auto& u = c.unit;
  fmt::print("{} ({}{}){}{}{}, {} commissioning(s)\n", u.key, u.kind, u.model.empty() ? "" : ", model " + u.model,
             u.airframe.empty() ? "" : " on " + u.airframe, u.position.empty() ? "" : " at " + u.position,
             u.esc_node_id ? fmt::format(", ESC node {}", *u.esc_node_id) : "", u.commissionings);
  for (const auto& s : c.latest) {
    fmt::print("  {:<22} {:<36} {}\n", s.value.quantity, describe(s), provenance_line(s.provenance));
  }
  return 0;
}

int print_history(const DbOptions& o) {
  const auto history = open(o)->history(o.key);
  if (o.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& c : history) {
      j.push_back(to_json(c));
    }
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  for (const auto& c : history) {
    fmt::print("{}\n", provenance_line(c.provenance));
    for (const auto& ch : c.values) {
      std::string change = "first";
      if (ch.delta) {
        change = fmt::format("{:+} {} from {}{}", *ch.delta, ch.value.unit, *ch.previous,
                             ch.relative ? fmt::format(" ({:+.1f}%)", 100.0 * *ch.relative) : "");
      }
      fmt::print("  {:<22} {:>12} {:<4} {}\n", ch.value.quantity, ch.value.value, ch.value.unit, change);
    }
  }
  return 0;
}

int print_drift(const DbOptions& o) {
  const auto flags = open(o)->drift({o.tolerance, o.population_tolerance, o.min_population});
  if (o.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& f : flags) {
      j.push_back(to_json(f));
    }
    fmt::print("{}\n", j.dump(2));
  } else if (flags.empty()) {
    fmt::print("no drift beyond {:.1f}% of the previous value or {:.1f}% of the model's median\n", 100.0 * o.tolerance,
               100.0 * o.population_tolerance);
  } else {
    for (const auto& f : flags) {
      fmt::print("{:<18} {:<20} {} {}: {:+.1f}% vs {} {}{} (record {})\n", f.key, f.quantity, f.value, f.unit,
                 100.0 * f.relative, f.against, f.reference, f.sigmas ? fmt::format(", {:.1f} sigma", *f.sigmas) : "",
                 short_id(f.record_id));
    }
  }
  // Drift is a finding, like a measurement outside its limits.
  return flags.empty() ? exit_code::ok : exit_code::out_of_limits;
}

nlohmann::json read_record(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw BadInput(fmt::format("{}: cannot read the record file", path));
  }
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw BadInput(fmt::format("{}: not a JSON record: {}", path, e.what()));
  }
}

int run_import(const DbOptions& o) {
  if (o.records.size() == 1 && std::filesystem::is_directory(o.records[0])) {
    const auto done = import_folder(*open(o), o.records[0]);
    if (o.json) {
      fmt::print("{}\n", nlohmann::json{{"imported", done.imported},
                                        {"already_stored", done.already_stored},
                                        {"values_stored", done.values}}
                             .dump(2));
    } else {
      fmt::print("{}: imported {} record(s), {} value(s); {} already stored\n", o.records[0], done.imported,
                 done.values, done.already_stored);
    }
    return 0;
  }
  // Parse every file before the first write, so that a file that is not JSON stores nothing.
  std::vector<nlohmann::json> records;
  for (const auto& path : o.records) {
    records.push_back(read_record(path));
  }
  auto store = open(o);
  nlohmann::json results = nlohmann::json::array();
  for (std::size_t i = 0; i < records.size(); ++i) {
    ImportResult r;
    try {
      r = store->import_record(records[i]);
    } catch (const BadInput& e) {
      throw BadInput(fmt::format("{}: {}", o.records[i], e.what()));
    }
    if (o.json) {
      results.push_back(to_json(r));
    } else {
      fmt::print("{}: imported record {} ({}), {} value(s){}{}\n", o.records[i], r.record_id, r.procedure,
                 r.values_stored, r.keys.empty() ? "" : " for ", fmt::join(r.keys, ", "));
    }
  }
  if (o.json) {
    fmt::print("{}\n", results.dump(2));
  }
  return 0;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw BadInput(fmt::format("{}: cannot read the model file", path));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    fmt::print("{}", text);
    return;
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out || !(out << text)) {
      throw DeviceError(fmt::format("cannot write {}", tmp));
    }
  }
  std::filesystem::rename(tmp, path);
}

int run_export(const DbOptions& o) {
  if (!o.model.empty() && o.format != "gazebo-classic" && o.format != "gz-sim") {
    throw BadInput(fmt::format("export --model: only with --format gazebo-classic or gz-sim, not {}", o.format));
  }
  auto store = open(o);
  const auto values = store->all_values();
  std::string text;
  if (o.format == "json") {
    text = export_json(values, store->all_records(), store->schema_version()).dump(2) + "\n";
  } else if (o.format == "csv") {
    text = export_csv(values);
  } else if (o.format == "gazebo-classic" || o.format == "gz-sim") {
    if (o.airframe.empty()) {
      throw BadInput(fmt::format("export --format {}: --airframe NAME is required", o.format));
    }
    const SdfFlavor flavor = o.format == "gz-sim" ? SdfFlavor::gz_sim : SdfFlavor::gazebo_classic;
    if (o.model.empty()) {
      text = export_sdf(values, o.airframe, flavor);
    } else {
      const auto patch = patch_sdf_model(read_text(o.model), o.model, values, o.airframe, flavor, o.allow_partial);
      for (const auto& change : patch.changes) {
        fmt::print(stderr, "{}: {}\n", o.model, change);
      }
      text = patch.text;
    }
  } else if (o.format == "kalibr") {
    text = export_kalibr(values);
  } else {
    throw BadInput(
        fmt::format("export --format: got \"{}\", expected json, csv, gazebo-classic, gz-sim or kalibr", o.format));
  }
  write_text(o.out, text);
  return 0;
}

int run_report(const DbOptions& o) {
  auto store = open(o);
  const auto files =
      reports::write_fleet_report(*store, o.out, o.title, {o.tolerance, o.population_tolerance, o.min_population});
  fmt::print("fleet: {} ({} unit page(s), {} record report(s))\n", files.index, files.unit_pages.size(),
             files.record_pages.size());
  return 0;
}

/// The store's failures are I/O (exit 3) but not a device's: say so in the message.
int store_guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const StoreError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return exit_code::device_failure;
  }
}

void add_drift_options(CLI::App* sub, DbOptions& o) {
  sub->add_option("--tolerance", o.tolerance, "Relative change that flags, as a fraction")->capture_default_str();
  sub->add_option("--population-tolerance", o.population_tolerance,
                  "Relative distance from the model's median that flags, as a fraction")
      ->capture_default_str();
  sub->add_option("--min-population", o.min_population, "Units of a model needed to compare against it")
      ->capture_default_str();
}

}  // namespace

void register_db(CLI::App& app, Runner& run) {
  auto o = std::make_shared<DbOptions>();
  auto* db = app.add_subcommand("db", "Calibration store: query, import records, export simulator/Kalibr files");
  db->require_subcommand(1);
  db->add_option("--db", o->url,
                 "Store URL: sqlite:///path/file.sqlite or postgresql://user@host/db (password from PGPASSWORD or "
                 "~/.pgpass; default sqlite://$XDG_DATA_HOME/timerig/calibration.sqlite)");
  db->add_flag("--json", o->json, "Print JSON for scripts");

  auto bind = [&run, o](CLI::App* sub, int (*body)(const DbOptions&)) {
    sub->fallthrough();  // --db and --json may follow the subcommand too
    sub->callback([&run, o, body] { run = [o, body] { return store_guarded([&] { return body(*o); }); }; });
  };

  bind(db->add_subcommand("units", "List calibrated units and sensor models"), print_units);

  auto* show = db->add_subcommand("show", "Latest calibration of a unit or model, with provenance");
  show->add_option("UNIT", o->key, "Unit serial or sensor model name")->required();
  bind(show, print_show);

  auto* history = db->add_subcommand("history", "Every commissioning of a unit, with the change from the previous");
  history->add_option("UNIT", o->key, "Unit serial or sensor model name")->required();
  bind(history, print_history);

  auto* drift = db->add_subcommand("drift", "Units whose latest value moved beyond a tolerance (exit 1 when any did)");
  add_drift_options(drift, *o);
  bind(drift, print_drift);

  auto* import_cmd = db->add_subcommand(
      "import", "Store records (each one transaction; duplicates are refused), or every new record of a folder");
  import_cmd->add_option("RECORD.json", o->records, "Record file(s), or one folder")->required();
  bind(import_cmd, run_import);

  auto* exp = db->add_subcommand("export", "Export: json, csv, gazebo-classic or gz-sim (per airframe), kalibr");
  exp->add_option("--format", o->format, "json, csv, gazebo-classic, gz-sim or kalibr")->capture_default_str();
  exp->add_option("--airframe", o->airframe, "Airframe whose motor models to export (gazebo-classic, gz-sim)");
  exp->add_option("--out", o->out, "Output file (default: stdout)");
  exp->add_option("--model", o->model,
                  "gazebo-classic, gz-sim: an SDF model whose motor plugins to patch in place (written to --out)");
  exp->add_flag("--allow-partial", o->allow_partial,
                "--model: write the model even when a motor has no commissioned unit or a unit no motor");
  bind(exp, run_export);

  auto* report = db->add_subcommand(
      "report", "Fleet page: every unit and sensor model with latest values, history and drift, as HTML");
  report->add_option("--out", o->out, "Folder for index.html, units/ and records/")->required();
  report->add_option("--title", o->title, "Title of the fleet page")->capture_default_str();
  add_drift_options(report, *o);
  bind(report, run_report);
}

}  // namespace timerig::cli
