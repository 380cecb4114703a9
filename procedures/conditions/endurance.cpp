#include "procedures/conditions/endurance.hpp"

#include <algorithm>
#include <fstream>

#include <fmt/format.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

namespace timerig::procedures::conditions {

EnduranceConfig EnduranceConfig::parse(const std::optional<config::ConfigNode>& node) {
  EnduranceConfig c;
  if (!node) {
    return c;
  }
  node->expect_map("an endurance map {window_s, alpha, max_creep_pct, max_memory_growth}");
  node->expect_keys({"window_s", "alpha", "max_creep_pct", "max_memory_growth"});
  c.window = from_seconds(node->number_or("window_s", to_seconds(c.window), config::Range::positive()));
  c.alpha = node->number_or("alpha", c.alpha, {0.0, 0.5, true, false});
  c.max_creep_pct = node->number_or("max_creep_pct", c.max_creep_pct, config::Range::non_negative());
  c.max_memory_growth = node->number_or("max_memory_growth", c.max_memory_growth, {1.0, 1e9});
  return c;
}

std::optional<std::size_t> process_rss_kb() {
  std::ifstream statm("/proc/self/statm");
  std::size_t size = 0, resident = 0;
  if (!(statm >> size >> resident)) {
    return std::nullopt;
  }
  return resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)) / 1024;
}

EnduranceWindows::EnduranceWindows(EnduranceConfig config, HostTime start,
                                   std::function<std::optional<std::size_t>()> memory_probe)
    : config_(config), start_(start), window_start_(start), memory_probe_(std::move(memory_probe)) {}

void EnduranceWindows::add(HostTime at, Duration latency) {
  while (at >= window_start_ + config_.window) {
    close_window(window_start_ + config_.window);
  }
  current_.add(latency);
}

void EnduranceWindows::close_window(HostTime end) {
  if (!current_.empty()) {
    WindowSummary w;
    w.index = windows_.size();
    w.start_s = to_seconds(window_start_ - start_);
    w.end_s = to_seconds(end - start_);
    w.n = current_.count();
    w.p50_us = current_.quantile_ns(0.5) * 1e-3;
    w.p99_us = current_.quantile_ns(0.99) * 1e-3;
    w.max_us = static_cast<double>(current_.max_ns()) * 1e-3;
    w.histogram_bytes = current_.memory_buckets() * sizeof(std::uint64_t) + sizeof(stats::LatencyHistogram);
    if (memory_probe_) {
      w.rss_kb = memory_probe_();
    }
    windows_.push_back(w);
  }
  current_.clear();
  window_start_ = end;
}

EnduranceVerdict EnduranceWindows::finish(HostTime end) {
  if (end > window_start_) {
    close_window(end);
  }
  EnduranceVerdict v;
  std::vector<double> p99s;
  for (const auto& w : windows_) {
    p99s.push_back(w.p99_us);
  }
  v.trend = mann_kendall(p99s);
  if (p99s.size() >= 2) {
    std::vector<double> head(p99s.begin(),
                             p99s.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(3, p99s.size())));
    const double reference = stats::sample_quantile(head, 0.5);
    v.creep_us = v.trend.sen_slope * static_cast<double>(p99s.size() - 1);
    v.creep_pct = reference > 0 ? 100.0 * v.creep_us / reference : 0.0;
  }
  v.creeping = v.trend.p_value < config_.alpha && v.trend.s > 0 && v.creep_pct > config_.max_creep_pct;
  if (!windows_.empty()) {
    // Real runs judge the process's resident memory; simulated ones the streaming structures.
    const bool rss = windows_.front().rss_kb && windows_.back().rss_kb && *windows_.front().rss_kb > 0;
    const double first =
        rss ? static_cast<double>(*windows_.front().rss_kb) : static_cast<double>(windows_.front().histogram_bytes);
    const double last =
        rss ? static_cast<double>(*windows_.back().rss_kb) : static_cast<double>(windows_.back().histogram_bytes);
    v.memory_growth = first > 0 ? last / first : 1.0;
    v.memory_flat = v.memory_growth <= config_.max_memory_growth;
  }
  return v;
}

void EnduranceWindows::apply_to(record::Record& rec, const EnduranceVerdict& v) const {
  // Only a significant upward trend counts as creep; the raw slope of a flat run is noise.
  const bool significant = v.trend.p_value < config_.alpha && v.trend.s > 0;
  rec.measure({.name = "endurance_p99_creep",
               .value = significant ? v.creep_pct : 0.0,
               .unit = "%",
               .limits = {.high = config_.max_creep_pct},
               .description = fmt::format("significant growth of the windowed p99 over {} windows (Sen slope × "
                                          "windows: {:.3g} %, Mann-Kendall z = {:.2f}, p = {:.3g}, alpha {})",
                                          windows_.size(), v.creep_pct, v.trend.z, v.trend.p_value, config_.alpha)});
  rec.measure({.name = "endurance_p99_trend_p_value",
               .value = v.trend.p_value,
               .unit = "",
               .description = "two-sided Mann-Kendall p-value of the windowed p99"});
  rec.measure({.name = "endurance_memory_growth",
               .value = v.memory_growth,
               .unit = "ratio",
               .limits = {.high = config_.max_memory_growth},
               .description = "memory of the last window over the first (streaming histograms stay flat)"});
  nlohmann::json windows = nlohmann::json::array();
  record::Series p99{.label = "p99", .style = "line"};
  record::Series p50{.label = "p50", .style = "line"};
  record::Series mem{.label = "memory", .style = "step"};
  for (const auto& w : windows_) {
    nlohmann::json wj = {
        {"index", w.index},   {"start_s", w.start_s}, {"end_s", w.end_s},   {"n", w.n},
        {"p50_us", w.p50_us}, {"p99_us", w.p99_us},   {"max_us", w.max_us}, {"histogram_bytes", w.histogram_bytes}};
    if (w.rss_kb) {
      wj["rss_kb"] = *w.rss_kb;
    }
    windows.push_back(wj);
    const double t = (w.start_s + w.end_s) / 2;
    p50.point(t, w.p50_us);
    p99.point(t, w.p99_us);
    mem.point(t, w.rss_kb ? static_cast<double>(*w.rss_kb) : static_cast<double>(w.histogram_bytes) / 1024.0);
  }
  rec.results()["endurance"] = {{"window_s", to_seconds(config_.window)},
                                {"windows", windows},
                                {"mann_kendall",
                                 {{"s", v.trend.s},
                                  {"z", v.trend.z},
                                  {"p_value", v.trend.p_value},
                                  {"sen_slope_us_per_window", v.trend.sen_slope}}},
                                {"creep_us", v.creep_us},
                                {"creep_pct", v.creep_pct},
                                {"creeping", v.creeping},
                                {"memory_growth", v.memory_growth},
                                {"memory_flat", v.memory_flat}};
  rec.add_plot(record::Plot("endurance-windowed-p99",
                            fmt::format("Windowed latency over the endurance run ({:g} s windows)",
                                        to_seconds(config_.window)),
                            record::Plot::Kind::line, "time (s)", "latency (us)")
                   .add(std::move(p99))
                   .add(std::move(p50)));
  const bool rss = !windows_.empty() && windows_.front().rss_kb.has_value();
  rec.add_plot(record::Plot("endurance-memory",
                            rss ? "Process resident memory per window" : "Streaming histogram memory per window",
                            record::Plot::Kind::line, "time (s)", "memory (KiB)")
                   .add(std::move(mem)));
}

}  // namespace timerig::procedures::conditions
