// Reading BUDGET.yaml and turning recorded histograms into stages.
#include <filesystem>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "reports/budget.hpp"
#include "reports/record_report.hpp"

namespace timerig::reports {

namespace {

double unit_scale_ns(const std::string& unit) {
  if (unit == "ns") return 1.0;
  if (unit == "us" || unit == "µs") return 1e3;
  if (unit == "ms") return 1e6;
  if (unit == "s") return 1e9;
  return 0.0;
}

/// "latency (ms)" -> "ms".
std::string unit_from_label(const std::string& label) {
  const auto open = label.rfind('(');
  const auto close = label.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) {
    return "";
  }
  return label.substr(open + 1, close - open - 1);
}

/// The `db:` of a stage as open_store takes it: sqlite:///abs, sqlite://rel or a bare path (relative
/// ones against the budget file's folder), or postgresql://... as given. A SQLite file must exist:
/// opening a missing one would create an empty store and hide the typo.
std::string resolve_db_url(const config::ConfigNode& from, const std::filesystem::path& base) {
  const std::string db = from.string("db");
  constexpr std::string_view kSqlite = "sqlite://";
  if (db.find("://") != std::string::npos && db.rfind(kSqlite, 0) != 0) {
    if (db.rfind("postgresql://", 0) != 0 && db.rfind("postgres://", 0) != 0) {
      from.fail("db", "sqlite:///path/file.sqlite, a SQLite file path, or postgresql://user@host/db");
    }
    return db;
  }
  std::filesystem::path file = db.rfind(kSqlite, 0) == 0 ? db.substr(kSqlite.size()) : db;
  if (file.empty()) {
    from.fail("db", "sqlite:///path/file.sqlite, a SQLite file path, or postgresql://user@host/db");
  }
  if (file.is_relative()) {
    file = (base / file).lexically_normal();
  }
  if (!std::filesystem::is_regular_file(file)) {
    from.fail("db", fmt::format("an existing calibration DB (no file {})", file.string()));
  }
  return std::string(kSqlite) + file.string();
}

}  // namespace

stats::DistributionPtr stage_from_record(const std::string& path, const std::string& plot_id, const std::string& unit) {
  return stage_from_record_json(load_record(path), path, plot_id, unit);
}

stats::DistributionPtr stage_from_record_json(const nlohmann::json& record, const std::string& path,
                                              const std::string& plot_id, const std::string& unit) {
  const auto plots = record.value("raw", nlohmann::json::object()).value("plots", nlohmann::json::array());
  for (const auto& plot : plots) {
    if (plot.value("kind", std::string{}) != "histogram") {
      continue;
    }
    if (!plot_id.empty() && plot.value("id", std::string{}) != plot_id) {
      continue;
    }
    const std::string u = unit.empty() ? unit_from_label(plot.value("x_label", std::string{})) : unit;
    const double scale = unit_scale_ns(u);
    if (scale == 0.0) {
      throw BadInput(
          fmt::format("{}: plot '{}': cannot tell the latency unit from x_label \"{}\"; add unit: ms|us|ns|s", path,
                      plot.value("id", std::string{}), plot.value("x_label", std::string{})));
    }
    const auto& s = plot.at("series").at(0);
    std::vector<double> centres, counts;
    for (const auto& x : s.at("x")) {
      centres.push_back(x.get<double>() * scale);
    }
    for (const auto& y : s.at("y")) {
      counts.push_back(y.get<double>());
    }
    // Re-bin on the histogram's own resolution: the budget grid re-discretizes it later.
    double step = 0;
    for (std::size_t i = 1; i < centres.size(); ++i) {
      const double d = std::abs(centres[i] - centres[i - 1]);
      step = step == 0 ? d : std::min(step, d);
    }
    if (step <= 0) {
      step = std::max(1.0, centres.front() * 1e-3);
    }
    return std::make_shared<GridDistribution>(GridPmf::from_histogram(centres, counts, step),
                                              path + "#" + plot.value("id", std::string{}));
  }
  throw BadInput(plot_id.empty() ? fmt::format("{}: the record has no histogram plot in raw.plots", path)
                                 : fmt::format("{}: the record has no histogram plot with id '{}'", path, plot_id));
}

BudgetSpec parse_budget(const config::ConfigNode& root) {
  root.expect_map("a budget: {budget, speed_m_s, freshness_budget_ms, stages}");
  root.expect_keys({"budget", "description", "speed_m_s", "freshness_budget_ms", "stages"});
  BudgetSpec spec;
  spec.file = root.file();
  spec.name = root.string("budget");
  spec.speed_m_s = root.number("speed_m_s", config::Range::non_negative());
  spec.freshness_budget_ms = root.number("freshness_budget_ms", config::Range::positive());
  const auto stages = root.child("stages");
  if (!stages.is_sequence() || stages.items().empty()) {
    stages.fail_here("a list of stages, each {name, <distribution>} or {name, from: ...}");
  }
  const auto base = std::filesystem::path(root.file()).parent_path();
  for (const auto& node : stages.items()) {
    node.expect_map("a stage {name, <distribution>} or {name, from: ...}");
    BudgetStage stage;
    stage.name = node.string("name");
    for (const auto& other : spec.stages) {
      if (other.name == stage.name) {
        node.fail("name", "a stage name not used before in this budget");
      }
    }
    if (node.has("from")) {
      node.expect_keys({"name", "from"});
      const auto from = node.child("from");
      if (from.is_map() && from.has("db")) {
        from.expect_keys({"db", "key", "quantity", "plot", "unit"});
        const std::string url = resolve_db_url(from, base);
        const std::string key = from.string("key");
        const std::string quantity = from.string("quantity");
        const std::string plot = from.string_or("plot", "");
        const std::string unit = from.choice_or("unit", {"ns", "us", "ms", "s"}, "");
        try {
          auto db_stage = stage_from_db(url, key, quantity, plot, unit);
          stage.distribution = std::move(db_stage.distribution);
          stage.source = std::move(db_stage.source);
        } catch (const BadInput& e) {
          from.fail_here(fmt::format("a calibration DB value {}/{} with a latency histogram or stored quantiles ({})",
                                     key, quantity, e.what()));
        }
        spec.stages.push_back(std::move(stage));
        continue;
      }
      std::string file, plot, unit;
      if (from.is_scalar()) {
        file = from.as_string();
      } else {
        from.expect_map("a record path, {record, plot, unit} or {db, key, quantity, plot, unit}");
        from.expect_keys({"record", "plot", "unit"});
        file = from.string("record");
        plot = from.string_or("plot", "");
        unit = from.choice_or("unit", {"ns", "us", "ms", "s"}, "");
      }
      const auto resolved = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : base / file;
      try {
        stage.distribution = stage_from_record(resolved.string(), plot, unit);
      } catch (const BadInput& e) {
        from.fail_here(fmt::format("a record with a latency histogram ({})", e.what()));
      }
      stage.source = resolved.string();
    } else {
      stage.distribution = stats::parse_distribution(node, {"name"});
      stage.source = "given";
    }
    spec.stages.push_back(std::move(stage));
  }
  return spec;
}

BudgetSpec load_budget(const std::string& path) { return parse_budget(config::ConfigNode::load_file(path)); }

}  // namespace timerig::reports
