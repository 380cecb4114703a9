#include "core/record/plot.hpp"

#include <algorithm>
#include <cmath>

namespace timerig::record {

using nlohmann::json;

json Series::to_json() const {
  json j = {{"label", label}, {"x", x}, {"y", y}};
  if (!style.empty()) {
    j["style"] = style;
  }
  if (!lower.empty()) {
    j["lower"] = lower;
  }
  if (!upper.empty()) {
    j["upper"] = upper;
  }
  return j;
}

Series bucket_bars(std::string label, const stats::LatencyHistogram& h, double unit_ns) {
  Series s{.label = std::move(label), .style = "bars"};
  for (const auto& b : h.buckets_json()) {
    s.point(b[0].get<double>() / unit_ns, b[2].get<double>());
  }
  return s;
}

Series rebinned_bars(std::string label, const stats::LatencyHistogram& h, double unit_ns, int bins) {
  const double lo = h.quantile_ns(0.0001);
  const double hi = static_cast<double>(h.max_ns());
  const double width = std::max(1.0, (hi - lo) / bins);
  std::vector<double> counts(static_cast<std::size_t>(bins) + 1, 0.0);
  for (const auto& b : h.buckets_json()) {
    const double centre = b[0].get<double>() + b[1].get<double>() / 2;
    const auto i = static_cast<std::size_t>(std::clamp((centre - lo) / width, 0.0, static_cast<double>(bins)));
    counts[i] += b[2].get<double>();
  }
  Series s{.label = std::move(label)};
  for (std::size_t i = 0; i < counts.size(); ++i) {
    s.point((lo + (static_cast<double>(i) + 0.5) * width) / unit_ns, counts[i]);
  }
  return s;
}

Series sample_bars(std::string label, const std::vector<double>& sorted, int bins) {
  Series s{.label = std::move(label), .style = "bars"};
  if (sorted.empty()) {
    return s;
  }
  const double lo = sorted.front();
  const double hi = sorted.back();
  const double width = hi > lo ? (hi - lo) / bins : 1.0;
  s.y.assign(static_cast<std::size_t>(bins), 0.0);
  for (int i = 0; i < bins; ++i) {
    s.x.push_back(lo + (i + 0.5) * width);
  }
  for (const double v : sorted) {
    const int i = std::min(bins - 1, static_cast<int>((v - lo) / width));
    s.y[static_cast<std::size_t>(i)] += 1;
  }
  return s;
}

Plot::Plot(std::string id, std::string title, Kind kind, std::string x_label, std::string y_label)
    : id_(std::move(id)),
      title_(std::move(title)),
      kind_(kind),
      x_label_(std::move(x_label)),
      y_label_(std::move(y_label)) {}

Plot& Plot::add(Series series) {
  series_.push_back(std::move(series));
  return *this;
}

Plot& Plot::marker(std::string label, double x) {
  markers_.emplace_back(std::move(label), x);
  return *this;
}

Plot& Plot::percentile_markers(double p50, double p99, double p999) {
  return marker("p50", p50).marker("p99", p99).marker("p99.9", p999);
}

json Plot::to_json() const {
  static constexpr const char* kKinds[] = {"histogram", "line", "scatter", "timing"};
  json series = json::array();
  for (const auto& s : series_) {
    series.push_back(s.to_json());
  }
  json j = {{"id", id_},           {"title", title_},     {"kind", kKinds[static_cast<int>(kind_)]},
            {"x_label", x_label_}, {"y_label", y_label_}, {"series", series}};
  if (!markers_.empty()) {
    json markers = json::array();
    for (const auto& [label, x] : markers_) {
      markers.push_back({{"label", label}, {"x", x}});
    }
    j["markers"] = markers;
  }
  return j;
}

}  // namespace timerig::record
