#include "reports/budget.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "reports/record_report.hpp"

namespace timerig::reports {

namespace {
constexpr double kNsPerMs = 1e6;
constexpr std::size_t kHistogramBars = 160;

record::Plot histogram_plot(const BudgetSpec& spec, const BudgetResult& r) {
  // Re-bin the fine grid into bars a reader can see; y is probability density per ms.
  // Draw the range that holds all but 1e-5 of the mass; the far tail is invisible anyway.
  const double lo = r.total.quantile_ns(1e-5);
  const double hi = std::max(r.total.quantile_ns(1 - 1e-5), spec.freshness_budget_ms * kNsPerMs * 1.05);
  const double width = std::max((hi - lo) / kHistogramBars, r.total.step_ns);
  record::Series density{.label = "end to end", .style = "bars"};
  for (double edge = lo; edge < hi; edge += width) {
    const double mass = r.total.cdf(edge + width) - r.total.cdf(edge);
    density.point((edge + width / 2) / kNsPerMs, mass / (width / kNsPerMs));
  }
  return record::Plot("budget-end-to-end",
                      fmt::format("End-to-end latency of {} (convolution of {} stages)", spec.name, spec.stages.size()),
                      record::Plot::Kind::histogram, "latency (ms)", "probability density (1/ms)")
      .add(std::move(density))
      .percentile_markers(r.p50_ms, r.p99_ms, r.p999_ms)
      .marker("freshness budget", spec.freshness_budget_ms)
      .marker("sum of p99s", r.sum_of_p99_ms);
}

record::Plot cdf_plot(const BudgetSpec& spec, const BudgetResult& r) {
  record::Plot plot("budget-stage-cdfs", "Cumulative distribution of each stage and of the end-to-end latency",
                    record::Plot::Kind::line, "latency (ms)", "P(latency <= x)");
  const double hi = std::max(r.total.quantile_ns(1 - 1e-5), spec.freshness_budget_ms * kNsPerMs * 1.05);
  constexpr int kPoints = 300;
  auto curve = [&](const std::string& label, const auto& cdf) {
    record::Series s{.label = label, .style = "line"};
    for (int i = 0; i <= kPoints; ++i) {
      const double t = hi * i / kPoints;
      s.point(t / kNsPerMs, cdf(t));
    }
    plot.add(std::move(s));
  };
  for (const auto& s : spec.stages) {
    curve(s.name, [&](double t) { return s.distribution->cdf(t); });
  }
  curve("end to end", [&](double t) { return r.total.cdf(t); });
  plot.marker("freshness budget", spec.freshness_budget_ms);
  return plot;
}
}  // namespace

BudgetResult compose(const BudgetSpec& spec, std::size_t grid_bins) {
  if (spec.stages.empty()) {
    throw BadInput(spec.file + ": a budget needs at least one stage");
  }
  double span = 0;
  for (const auto& s : spec.stages) {
    span += s.distribution->upper_ns();
  }
  const double step = std::max(1.0, span / static_cast<double>(std::max<std::size_t>(grid_bins, 100)));

  BudgetResult r;
  bool first = true;
  double largest_p99 = -1;
  for (const auto& s : spec.stages) {
    const auto& d = *s.distribution;
    StageSummary sum{s.name,
                     s.source,
                     d.describe(),
                     d.mean_ns() / kNsPerMs,
                     d.quantile_ns(0.5) / kNsPerMs,
                     d.quantile_ns(0.99) / kNsPerMs,
                     d.quantile_ns(0.999) / kNsPerMs};
    r.sum_of_p99_ms += sum.p99_ms;
    if (sum.p99_ms > largest_p99) {
      largest_p99 = sum.p99_ms;
      r.dominant_stage = s.name;
    }
    r.stages.push_back(sum);
    const GridPmf g = GridPmf::from_distribution(d, step);
    r.total = first ? g : convolve(r.total, g);
    first = false;
  }
  r.mean_ms = r.total.mean_ns() / kNsPerMs;
  r.p50_ms = r.total.quantile_ns(0.5) / kNsPerMs;
  r.p99_ms = r.total.quantile_ns(0.99) / kNsPerMs;
  r.p999_ms = r.total.quantile_ns(0.999) / kNsPerMs;
  r.standoff_m = spec.speed_m_s * r.p99_ms / 1e3;
  r.closes = r.p99_ms <= spec.freshness_budget_ms;
  return r;
}

nlohmann::json budget_json(const BudgetSpec& spec, const BudgetResult& r) {
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : r.stages) {
    stages.push_back({{"name", s.name},
                      {"source", s.source},
                      {"distribution", s.description},
                      {"mean_ms", s.mean_ms},
                      {"p50_ms", s.p50_ms},
                      {"p99_ms", s.p99_ms},
                      {"p999_ms", s.p999_ms}});
  }
  return {{"budget", spec.name},
          {"p50_ms", r.p50_ms},
          {"p99_ms", r.p99_ms},
          {"p999_ms", r.p999_ms},
          {"mean_ms", r.mean_ms},
          {"sum_of_p99_ms", r.sum_of_p99_ms},
          {"dominant_stage", r.dominant_stage},
          {"speed_m_s", spec.speed_m_s},
          {"standoff_m", r.standoff_m},
          {"freshness_budget_ms", spec.freshness_budget_ms},
          {"closes", r.closes},
          {"grid_step_ms", r.total.step_ns / kNsPerMs},
          {"stages", stages}};
}

BaselineCheck check_baseline(const BudgetResult& result, const std::string& baseline_record, double tolerance_pct) {
  const auto j = load_record(baseline_record);
  const auto& results = j.at("results");
  if (!results.contains("p99_ms") || !results.at("p99_ms").is_number()) {
    throw BadInput(fmt::format("{}: the baseline is not a budget record (no results.p99_ms)", baseline_record));
  }
  BaselineCheck c;
  c.file = baseline_record;
  c.baseline_p99_ms = results.at("p99_ms").get<double>();
  c.tolerance_pct = tolerance_pct;
  c.widened_pct = c.baseline_p99_ms > 0 ? (result.p99_ms - c.baseline_p99_ms) / c.baseline_p99_ms * 100.0 : 0.0;
  c.passed = c.widened_pct <= tolerance_pct;
  return c;
}

record::Record budget_record(const BudgetSpec& spec, const BudgetResult& r, record::Provenance provenance,
                             const std::optional<BaselineCheck>& baseline) {
  record::Record rec("budget", "1.0", std::move(provenance));
  rec.subject() = {"budget", spec.name, ""};
  rec.measure({.name = "end_to_end_p99",
               .value = r.p99_ms,
               .unit = "ms",
               .limits = {.high = spec.freshness_budget_ms, .marginal_fraction = 0.1},
               .description = "p99 of the convolved stages against the consumer's freshness budget"});
  rec.measure({.name = "end_to_end_p50", .value = r.p50_ms, .unit = "ms"});
  rec.measure({.name = "end_to_end_p999", .value = r.p999_ms, .unit = "ms"});
  rec.measure({.name = "sum_of_stage_p99s",
               .value = r.sum_of_p99_ms,
               .unit = "ms",
               .description = "what adding percentiles would claim; the p99 of the sum is smaller"});
  rec.measure({.name = "standoff",
               .value = r.standoff_m,
               .unit = "m",
               .description = fmt::format("distance covered at {} m/s during the p99", spec.speed_m_s)});
  if (baseline) {
    rec.measure({.name = "p99_widening_vs_baseline",
                 .value = baseline->widened_pct,
                 .unit = "%",
                 .limits = {.high = baseline->tolerance_pct},
                 .description = fmt::format("against {} (p99 {} ms)", baseline->file, baseline->baseline_p99_ms)});
  }
  auto j = budget_json(spec, r);
  j.erase("budget");
  rec.results() = j;
  if (baseline) {
    rec.results()["baseline"] = {{"file", baseline->file},
                                 {"p99_ms", baseline->baseline_p99_ms},
                                 {"widened_pct", baseline->widened_pct},
                                 {"tolerance_pct", baseline->tolerance_pct}};
  }
  rec.add_plot(histogram_plot(spec, r));
  rec.add_plot(cdf_plot(spec, r));
  rec.note(fmt::format("{} stages composed by convolution on a {:.4g} ms grid from {}", spec.stages.size(),
                       r.total.step_ns / kNsPerMs, spec.file));
  return rec;
}

std::string budget_text(const BudgetSpec& spec, const BudgetResult& r, const std::optional<BaselineCheck>& baseline) {
  std::string out = fmt::format("budget {} ({} stages)\n", spec.name, spec.stages.size());
  out += fmt::format("  {:<28} {:>10} {:>10} {:>10}\n", "stage", "p50 ms", "p99 ms", "p99.9 ms");
  for (const auto& s : r.stages) {
    out += fmt::format("  {:<28} {:>10.2f} {:>10.2f} {:>10.2f}{}\n", s.name, s.p50_ms, s.p99_ms, s.p999_ms,
                       s.name == r.dominant_stage ? "  <- dominant" : "");
  }
  out +=
      fmt::format("  {:<28} {:>10.2f} {:>10.2f} {:>10.2f}\n", "end to end (convolved)", r.p50_ms, r.p99_ms, r.p999_ms);
  out +=
      fmt::format("  sum of p99s {:.2f} ms vs p99 of the sum {:.2f} ms (adding percentiles overstates by {:.2f} ms)\n",
                  r.sum_of_p99_ms, r.p99_ms, r.sum_of_p99_ms - r.p99_ms);
  out += fmt::format("  standoff at {} m/s: {:.2f} m\n", spec.speed_m_s, r.standoff_m);
  out += fmt::format(
      "  freshness budget {} ms: {}\n", spec.freshness_budget_ms,
      r.closes ? "closes" : fmt::format("DOES NOT CLOSE (p99 over by {:.2f} ms)", r.p99_ms - spec.freshness_budget_ms));
  for (const auto& s : r.stages) {
    if (s.source != "given") {
      out += fmt::format("  {} from {}\n", s.name, s.source);
    }
  }
  if (baseline) {
    out += fmt::format("  baseline p99 {:.2f} ms: widened {:+.2f} % (tolerance {} %): {}\n", baseline->baseline_p99_ms,
                       baseline->widened_pct, baseline->tolerance_pct, baseline->passed ? "ok" : "FAIL");
  }
  return out;
}

}  // namespace timerig::reports
