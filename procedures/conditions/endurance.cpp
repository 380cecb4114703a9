#include "procedures/conditions/endurance.hpp"

#include <algorithm>
#include <cstddef>
#include <fstream>

#include <fmt/format.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#if defined(__SANITIZE_ADDRESS__)
#define TIMERIG_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TIMERIG_ASAN 1
#endif
#endif
#ifndef TIMERIG_ASAN
#define TIMERIG_ASAN 0
#endif
#if TIMERIG_ASAN
// Part of every sanitizer runtime's allocator interface; GCC 12 ships no header that declares it.
extern "C" std::size_t __sanitizer_get_current_allocated_bytes();
#endif

namespace timerig::procedures::conditions {

EnduranceConfig EnduranceConfig::parse(const std::optional<config::ConfigNode>& node) {
  EnduranceConfig c;
  if (!node) {
    return c;
  }
  node->expect_map("an endurance map {window_s, alpha, max_creep_pct, max_memory_growth, max_memory_creep_kb}");
  node->expect_keys({"window_s", "alpha", "max_creep_pct", "max_memory_growth", "max_memory_creep_kb"});
  c.window = from_seconds(node->number_or("window_s", to_seconds(c.window), config::Range::positive()));
  c.alpha = node->number_or("alpha", c.alpha, {0.0, 0.5, true, false});
  c.max_creep_pct = node->number_or("max_creep_pct", c.max_creep_pct, config::Range::non_negative());
  c.max_memory_growth = node->number_or("max_memory_growth", c.max_memory_growth, {1.0, 1e9});
  c.max_memory_creep_kb = node->number_or("max_memory_creep_kb", c.max_memory_creep_kb, config::Range::non_negative());
  return c;
}

std::optional<std::size_t> process_rss_kb() {
#if TIMERIG_ASAN
  // AddressSanitizer keeps freed blocks in its quarantine (up to 256 MB) before reusing them, so
  // the resident size of a sanitized process grows with allocation churn alone: its allocator's
  // live bytes are the process's memory there.
  return __sanitizer_get_current_allocated_bytes() / 1024;
#else
  std::ifstream statm("/proc/self/statm");
  std::size_t size = 0, resident = 0;
  if (!(statm >> size >> resident)) {
    return std::nullopt;
  }
  return resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)) / 1024;
#endif
}

EnduranceWindows::EnduranceWindows(EnduranceConfig config, HostTime start, Probe memory_probe, Probe objects_probe)
    : config_(config),
      start_(start),
      window_start_(start),
      memory_probe_(std::move(memory_probe)),
      objects_probe_(std::move(objects_probe)) {}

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
    if (objects_probe_) {
      w.live_objects = objects_probe_();
    }
    windows_.push_back(w);
  }
  current_.clear();
  window_start_ = end;
}

void EnduranceWindows::judge_memory_trend(EnduranceVerdict& v) const {
  // The first window holds the start-up (allocators and caches filling): the trend is judged after it.
  std::vector<double> rss;
  std::vector<double> objects;
  for (std::size_t i = windows_.size() > 3 ? 1 : 0; i < windows_.size(); ++i) {
    if (windows_[i].rss_kb) {
      rss.push_back(static_cast<double>(*windows_[i].rss_kb));
    }
    if (windows_[i].live_objects) {
      objects.push_back(static_cast<double>(*windows_[i].live_objects));
    }
  }
  const auto significant_rise = [this](const TrendTest& t) { return t.p_value < config_.alpha && t.s > 0; };
  if (rss.size() >= 3) {
    v.memory_trend = mann_kendall(rss);
    v.memory_creep_kb = v.memory_trend.sen_slope * static_cast<double>(rss.size() - 1);
    v.memory_creeping = significant_rise(v.memory_trend) && v.memory_creep_kb > config_.max_memory_creep_kb;
  }
  if (objects.size() >= 3) {
    v.objects_trend = mann_kendall(objects);
    const double growth = v.objects_trend.sen_slope * static_cast<double>(objects.size() - 1);
    v.objects_creeping = significant_rise(v.objects_trend) && growth > 1.0 + 0.1 * stats::sample_quantile(objects, 0.5);
  }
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
    // The process's resident memory where it could be read, else the streaming structures.
    const bool rss = windows_.front().rss_kb && windows_.back().rss_kb && *windows_.front().rss_kb > 0;
    const double first =
        rss ? static_cast<double>(*windows_.front().rss_kb) : static_cast<double>(windows_.front().histogram_bytes);
    const double last =
        rss ? static_cast<double>(*windows_.back().rss_kb) : static_cast<double>(windows_.back().histogram_bytes);
    v.memory_growth = first > 0 ? last / first : 1.0;
    judge_memory_trend(v);
    v.memory_flat = v.memory_growth <= config_.max_memory_growth && !v.memory_creeping && !v.objects_creeping;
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
               .description = "resident memory of the last window over the first (the streaming histograms' where "
                              "it cannot be read)"});
  rec.measure({.name = "endurance_memory_creep_kb",
               .value = v.memory_creeping ? v.memory_creep_kb : 0.0,
               .unit = "kB",
               .limits = {.high = config_.max_memory_creep_kb},
               .description = fmt::format("significant growth of the resident memory from window to window (a leak; "
                                          "Sen slope x windows: {:.0f} kB, Mann-Kendall p = {:.3g})",
                                          v.memory_creep_kb, v.memory_trend.p_value)});
  rec.measure({.name = "endurance_live_objects_creeping",
               .value = v.objects_creeping ? 1.0 : 0.0,
               .unit = "",
               .limits = {.high = 0.0},
               .description = fmt::format("1 when the run's live work objects grow significantly from window to "
                                          "window, by more than a tenth (Mann-Kendall p = {:.3g})",
                                          v.objects_trend.p_value)});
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
    if (w.live_objects) {
      wj["live_objects"] = *w.live_objects;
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
                                {"memory_trend_p_value", v.memory_trend.p_value},
                                {"memory_creep_kb", v.memory_creep_kb},
                                {"memory_creeping", v.memory_creeping},
                                {"live_objects_creeping", v.objects_creeping},
                                {"memory_flat", v.memory_flat}};
  rec.add_plot(
      record::Plot("endurance-windowed-p99",
                   fmt::format("Windowed latency over the endurance run ({:g} s windows)", to_seconds(config_.window)),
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
