#include "procedures/camera_latency/results.hpp"

#include "procedures/camera_latency/quantile_interval.hpp"

#include <algorithm>
#include <cmath>

namespace timerig::procedures::camera_latency {

using nlohmann::json;

namespace {

json estimate_json(const Estimate& e) { return record::with_uncertainty(e.value, e.sigma); }

json histogram_plot(const std::vector<double>& sorted, const json& summary) {
  constexpr int kBins = 60;
  const double lo = sorted.front();
  const double hi = sorted.back();
  const double width = hi > lo ? (hi - lo) / kBins : 1.0;
  std::vector<double> x(kBins);
  std::vector<double> y(kBins, 0.0);
  for (int i = 0; i < kBins; ++i) {
    x[static_cast<std::size_t>(i)] = lo + (i + 0.5) * width;
  }
  for (const double v : sorted) {
    const int i = std::min(kBins - 1, static_cast<int>((v - lo) / width));
    y[static_cast<std::size_t>(i)] += 1;
  }
  return json{{"id", "camera_latency_measure_to_arrival"},
              {"title", "t_measure -> host arrival"},
              {"kind", "histogram"},
              {"x_label", "latency (us)"},
              {"y_label", "frames"},
              {"series", json::array({json{{"label", "frames"}, {"x", x}, {"y", y}, {"style", "bars"}}})},
              {"markers", json::array({json{{"label", "p50"}, {"x", summary["p50"]}},
                                       json{{"label", "p99"}, {"x", summary["p99"]}},
                                       json{{"label", "p99.9"}, {"x", summary["p999"]}}})}};
}

json timing_plot(const ResultsInput& in) {
  std::vector<double> x;
  std::vector<double> y;
  if (in.rolling) {
    // Each flash's band: its centroid row against when the flash came after the stamp. The fit line
    // is the rolling shutter: slope = line time.
    for (const auto& o : in.observations) {
      if (!o.touches_edge) {
        x.push_back(o.centroid_row);
        y.push_back(o.tau_us);
      }
    }
    // The fit passes through the centre row at the stamp -> t_measure offset, with slope = line time.
    json series = json::array({json{{"label", "flashes"}, {"x", x}, {"y", y}, {"style", "points"}}});
    if (!x.empty()) {
      const auto [mn, mx] = std::minmax_element(x.begin(), x.end());
      std::vector<double> fx = {*mn, *mx};
      std::vector<double> fy;
      for (const double row : fx) {
        fy.push_back(in.stamp_to_measure_us.value + in.line_time_us.value * (row - in.centre_row));
      }
      series.push_back(json{{"label", "fit"}, {"x", fx}, {"y", fy}, {"style", "line"}});
    }
    return json{{"id", "camera_latency_rolling_shutter"},
                {"title", "Rolling shutter: band centroid row vs flash time after the driver stamp"},
                {"kind", "timing"},
                {"x_label", "row"},
                {"y_label", "flash centre - stamp (us)"},
                {"series", series}};
  }
  for (const auto& o : in.observations) {
    x.push_back(o.tau_us - o.width_us / 2);
    y.push_back(o.light);
  }
  return json{{"id", "camera_latency_global_shutter"},
              {"title", "Global shutter: light collected vs flash time after the driver stamp"},
              {"kind", "timing"},
              {"x_label", "flash rise - stamp (us)"},
              {"y_label", "mean light (DN)"},
              {"series", json::array({json{{"label", "flashes"}, {"x", x}, {"y", y}, {"style", "points"}}})}};
}

}  // namespace

void write_results(record::Record& record, const ResultsInput& in) {
  std::vector<double> sorted = in.measure_to_arrival_us;
  std::sort(sorted.begin(), sorted.end());
  const double s2m_sigma = in.stamp_to_measure_us.sigma;
  // Every age subtracts the same calibrated stamp offset: its error shifts every quantile alike.
  const auto q = [&](double p) { return widen(quantile_interval(sorted, p), s2m_sigma); };
  const QuantileInterval p50 = q(0.5);
  const QuantileInterval p90 = q(0.9);
  const QuantileInterval p99 = q(0.99);
  const QuantileInterval p999 = q(0.999);
  double mean = 0.0;
  for (const double v : sorted) {
    mean += v;
  }
  mean /= static_cast<double>(sorted.size());
  double ss = 0.0;
  for (const double v : sorted) {
    ss += (v - mean) * (v - mean);
  }
  const double sd = sorted.size() > 1 ? std::sqrt(ss / static_cast<double>(sorted.size() - 1)) : 0.0;

  const auto or_null = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json arrival{{"p50", p50.value},     {"p90", p90.value},      {"p99", p99.value}, {"p999", p999.value},
               {"max", sorted.back()}, {"min", sorted.front()}, {"mean", mean},     {"n", sorted.size()}};
  json sigmas{{"max", s2m_sigma}, {"mean", std::hypot(sd / std::sqrt(static_cast<double>(sorted.size())), s2m_sigma)}};
  json ci95 = json::object();
  json reasons = json::object();
  for (const auto& [key, qi] : {std::pair{"p50", &p50}, {"p90", &p90}, {"p99", &p99}, {"p999", &p999}}) {
    sigmas[key] = or_null(qi->sigma());
    ci95[key] = json::array({or_null(qi->low), or_null(qi->high)});
    if (!qi->unbounded_reason.empty()) {
      reasons[key] = qi->unbounded_reason;
    }
  }
  arrival["uncertainty_us"] = sigmas;
  arrival["ci95_us"] = ci95;
  if (!reasons.empty()) {
    arrival["unbounded"] = reasons;
  }

  std::size_t clear = 0;
  for (const auto& o : in.observations) {
    clear += o.touches_edge ? 0 : 1;
  }
  auto& r = record.results();
  r["shutter"] = in.rolling ? "rolling" : "global";
  r["exposure_us"] = estimate_json(in.exposure_us);
  if (in.rolling) {
    r["line_time_us"] = estimate_json(in.line_time_us);
  } else {
    r["line_time_us"] = {
        {"value", nullptr},
        {"uncertainty_us", nullptr},
        {"reason", "global shutter: every row exposes over the same window, so there is no line time"}};
  }
  r["stamp_to_measure_us"] = estimate_json(in.stamp_to_measure_us);
  r["measure_to_arrival_us"] = arrival;
  r["stamp_meaning"] = in.stamp_meaning;
  r["frames"] = {{"received", in.measure_to_arrival_us.size()},
                 {"dropped", in.dropped},
                 {"duplicated", in.duplicated},
                 {"incomplete", in.incomplete}};
  r["flashes"] = {{"fired", in.flashes_fired}, {"seen", in.observations.size()}, {"clear_of_edges", clear}};
  r["led_roi"] = {{"x", in.led_roi.x}, {"y", in.led_roi.y}, {"width", in.led_roi.width}, {"height", in.led_roi.height}};
  // The LED's clock model (a rig's sync): one error for every flash, added once to the offset.
  r["led_shared_uncertainty_us"] = in.led_shared_sigma_us;
  if (in.band_residual_us) {
    r["band_residual_us"] = *in.band_residual_us;
  }
  const auto cal = [&](const std::string& quantity, double value, std::optional<double> sigma) {
    json v{{"kind", "sensor_model"}, {"key", in.model}, {"quantity", quantity}, {"value", value}, {"unit", "us"}};
    if (sigma) {
      v["uncertainty"] = *sigma;
    }
    return v;
  };
  const auto cal_quantile = [&](const std::string& quantity, const QuantileInterval& qi) {
    json v = cal(quantity, qi.value, qi.sigma());
    if (qi.low) {
      v["ci95_low"] = *qi.low;
    }
    if (qi.high) {
      v["ci95_high"] = *qi.high;
    }
    return v;
  };
  r["calibration"] =
      json::array({cal("exposure_us", in.exposure_us.value, in.exposure_us.sigma),
                   cal("stamp_to_measure_us", in.stamp_to_measure_us.value, in.stamp_to_measure_us.sigma),
                   cal_quantile("measure_to_arrival_p50_us", p50), cal_quantile("measure_to_arrival_p99_us", p99),
                   cal_quantile("measure_to_arrival_p999_us", p999)});
  if (in.rolling) {
    r["calibration"].push_back(cal("line_time_us", in.line_time_us.value, in.line_time_us.sigma));
  }

  const auto measure = [&](const std::string& name, double value, std::optional<double> sigma,
                           const std::string& what) {
    record::Measurement m;
    m.name = name;
    m.value = value;
    m.unit = "us";
    m.uncertainty = sigma;
    m.description = what;
    record.measure(m);
  };
  const auto quantile_what = [](const std::string& what, const QuantileInterval& qi) {
    return qi.unbounded_reason.empty() ? what : what + " (" + qi.unbounded_reason + ")";
  };
  measure("exposure", in.exposure_us.value, in.exposure_us.sigma, "exposure of a row");
  if (in.rolling) {
    measure("line_time", in.line_time_us.value, in.line_time_us.sigma, "rolling-shutter row-to-row delay");
  }
  measure("stamp_to_measure", in.stamp_to_measure_us.value, in.stamp_to_measure_us.sigma,
          "t_measure (centre row's exposure midpoint) - driver stamp");
  measure("measure_to_arrival_p50", p50.value, p50.sigma(), quantile_what("median age of a frame on arrival", p50));
  measure("measure_to_arrival_p99", p99.value, p99.sigma(),
          quantile_what("99th percentile age of a frame on arrival", p99));
  measure("measure_to_arrival_p999", p999.value, p999.sigma(),
          quantile_what("99.9th percentile age of a frame on arrival", p999));

  record.raw()["measure_to_arrival_histogram_us"] = in.histogram.buckets_json();
  record.raw()["plots"] = json::array({histogram_plot(sorted, arrival), timing_plot(in)});
}

}  // namespace timerig::procedures::camera_latency
