#pragma once
// End-to-end latency budgets. A budget is a chain of independent stages, each a latency
// distribution; the end-to-end distribution is their convolution (computed on a grid), so the
// p99 of the sum is a real percentile and not the sum of the stages' p99s — which overstates it,
// because the stages rarely peak together. The p99 is the number to design to: a 200 ms median with a
// 500 ms p99 is a 500 ms budget.
//
// BUDGET.yaml:
//   budget: uav-obstacle-avoidance
//   speed_m_s: 15
//   freshness_budget_ms: 500
//   stages:
//     - {name: camera_detection, dist: lognormal, median_ms: 150, sigma: 0.3}
//     - {name: planner, from: records/camera-latency.json}                 # its first histogram plot
//     - {name: esc, from: {record: run.json, plot: latency-hist, unit: us}}
//     - {name: camera, from: {db: sqlite://calibration.sqlite, key: acme-gs-640,
//                             quantity: measure_to_arrival_p99_us}}        # plot:, unit: optional

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config/config_node.hpp"
#include "core/record/record.hpp"
#include "core/stats/distribution.hpp"
#include "reports/grid_distribution.hpp"

namespace timerig::reports {

struct BudgetStage {
  std::string name;
  stats::DistributionPtr distribution;
  std::string source;  ///< "given" or the record it came from
};

struct BudgetSpec {
  std::string name;
  std::string file;
  double speed_m_s = 0.0;
  double freshness_budget_ms = 0.0;
  std::vector<BudgetStage> stages;
};

/// Reads BUDGET.yaml; every mistake names file, line and key. `from:` paths are relative to the file.
BudgetSpec load_budget(const std::string& path);
BudgetSpec parse_budget(const config::ConfigNode& root);

/// A histogram stage from a record file (its first histogram plot, or the one named `plot_id`).
/// `unit` is the x unit ("ns", "us", "ms", "s"); empty means: read it from the plot's x_label.
stats::DistributionPtr stage_from_record(const std::string& path, const std::string& plot_id, const std::string& unit);
/// The same from a record already read; `origin` names it in messages and in the distribution.
stats::DistributionPtr stage_from_record_json(const nlohmann::json& record, const std::string& origin,
                                              const std::string& plot_id, const std::string& unit);

/// Where a stage read from the calibration DB came from, and what it is.
struct DbStage {
  stats::DistributionPtr distribution;
  std::string source;  ///< the DB, key, quantity, record id, and whether a histogram or quantiles
};

/// A stage from the calibration DB at `url`: the latest stored value of `key`/`quantity` names its
/// record, whose histogram plot (the first, or `plot_id`) is the distribution; when that record has
/// no histogram (and no `plot_id` was asked for), an empirical distribution through the key's
/// stored quantiles of the same quantity family (`<stem>_p50_<unit>`, `_p99_`, `_p999_`, ...).
/// BadInput, saying what was looked for, when the key, quantity or both fallbacks are missing.
DbStage stage_from_db(const std::string& url, const std::string& key, const std::string& quantity,
                      const std::string& plot_id, const std::string& unit);

struct StageSummary {
  std::string name;
  std::string source;
  std::string description;
  double mean_ms = 0, p50_ms = 0, p99_ms = 0, p999_ms = 0;
};

struct BudgetResult {
  std::vector<StageSummary> stages;
  GridPmf total;
  double mean_ms = 0, p50_ms = 0, p99_ms = 0, p999_ms = 0;
  double sum_of_p99_ms = 0;
  std::string dominant_stage;  ///< the stage with the largest p99: the one that sets the envelope
  double standoff_m = 0;       ///< distance covered at speed_m_s during the end-to-end p99
  bool closes = false;         ///< p99 within freshness_budget_ms
};

/// Composes the stages by convolution on a grid of about `grid_bins` bins over the summed support.
BudgetResult compose(const BudgetSpec& spec, std::size_t grid_bins = 20000);

/// The `--json` form: p50_ms, p99_ms, p999_ms, sum_of_p99_ms, dominant_stage, standoff_m, closes, ...
nlohmann::json budget_json(const BudgetSpec& spec, const BudgetResult& result);

struct BaselineCheck {
  std::string file;
  double baseline_p99_ms = 0;
  double widened_pct = 0;
  double tolerance_pct = 0;
  bool passed = true;
};

/// Compares against a baseline budget record (its results.p99_ms): fails when the p99 widened by
/// more than `tolerance_pct` percent.
BaselineCheck check_baseline(const BudgetResult& result, const std::string& baseline_record, double tolerance_pct);

/// The budget as a record (procedure "budget"): measurements with limits, results, plots.
record::Record budget_record(const BudgetSpec& spec, const BudgetResult& result, record::Provenance provenance,
                             const std::optional<BaselineCheck>& baseline);

/// The human-readable summary `timerig budget` prints.
std::string budget_text(const BudgetSpec& spec, const BudgetResult& result,
                        const std::optional<BaselineCheck>& baseline);

}  // namespace timerig::reports
