#pragma once
// Typed builders of a record's plot views (`raw.plots`, schema $defs/plot), so that a procedure
// fills their fields instead of typing their JSON out by hand. A report draws any plot knowing
// nothing about the procedure that made it: histograms (with percentile markers), lines (with
// uncertainty bands), scatter plots and timing diagrams.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/stats/latency_histogram.hpp"

namespace timerig::record {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::string style;          ///< points | line | step | bars | band; empty: the plot kind's own
  std::vector<double> lower;  ///< band edges (as many as x), or none
  std::vector<double> upper;

  Series& point(double px, double py) {
    x.push_back(px);
    y.push_back(py);
    return *this;
  }
  [[nodiscard]] nlohmann::json to_json() const;
};

/// A histogram's non-empty buckets as bars at their lower edges, in `unit_ns` (1e3: microseconds).
Series bucket_bars(std::string label, const stats::LatencyHistogram& h, double unit_ns = 1.0);
/// A histogram re-binned onto `bins` equal bars between its p0.01 and its maximum, in `unit_ns`
/// (the log-linear buckets are too many to draw).
Series rebinned_bars(std::string label, const stats::LatencyHistogram& h, double unit_ns, int bins = 120);
/// A sample (ascending) binned onto `bins` equal bars between its minimum and maximum.
Series sample_bars(std::string label, const std::vector<double>& sorted, int bins = 60);

class Plot {
 public:
  enum class Kind { histogram, line, scatter, timing };

  Plot(std::string id, std::string title, Kind kind, std::string x_label, std::string y_label);

  Plot& add(Series series);
  Plot& marker(std::string label, double x);
  /// The p50 / p99 / p99.9 markers of a latency distribution.
  Plot& percentile_markers(double p50, double p99, double p999);
  [[nodiscard]] nlohmann::json to_json() const;

 private:
  std::string id_;
  std::string title_;
  Kind kind_;
  std::string x_label_;
  std::string y_label_;
  std::vector<Series> series_;
  std::vector<std::pair<std::string, double>> markers_;
};

}  // namespace timerig::record
