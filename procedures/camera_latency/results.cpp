#include "procedures/camera_latency/results.hpp"

#include "procedures/camera_latency/quantile_interval.hpp"

#include <algorithm>
#include <cmath>

namespace timerig::procedures::camera_latency {

using nlohmann::json;

namespace {

json estimate_json(const Estimate& e) { return record::with_uncertainty(e.value, e.sigma); }

record::Plot histogram_plot(const std::vector<double>& sorted, const json& summary) {
  return record::Plot("camera_latency_measure_to_arrival", "t_measure -> host arrival", record::Plot::Kind::histogram,
                      "latency (us)", "frames")
      .add(record::sample_bars("frames", sorted, 60))
      .percentile_markers(summary["p50"].get<double>(), summary["p99"].get<double>(), summary["p999"].get<double>());
}

// Each flash as a point against when it came after the driver stamp: a scatter of points, with the
// fitted line where the model is one (a rolling shutter's rows).
record::Plot timing_plot(const ResultsInput& in) {
  record::Series flashes{.label = "flashes", .style = "points"};
  if (in.rolling) {
    // Each flash's band: its centroid row against when the flash came after the stamp. The fit
    // passes through the centre row at the stamp -> t_measure offset, with slope = line time.
    for (const auto& o : in.observations) {
      if (!o.touches_edge) {
        flashes.point(o.centroid_row, o.tau_us);
      }
    }
    record::Plot plot("camera_latency_rolling_shutter",
                      "Rolling shutter: band centroid row vs flash time after the driver stamp",
                      record::Plot::Kind::scatter, "row", "flash centre - stamp (us)");
    if (!flashes.x.empty()) {
      const auto [mn, mx] = std::minmax_element(flashes.x.begin(), flashes.x.end());
      record::Series fit{.label = "fit", .style = "line"};
      for (const double row : {*mn, *mx}) {
        fit.point(row, in.stamp_to_measure_us.value + in.line_time_us.value * (row - in.centre_row));
      }
      plot.add(std::move(flashes)).add(std::move(fit));
    } else {
      plot.add(std::move(flashes));
    }
    return plot;
  }
  for (const auto& o : in.observations) {
    flashes.point(o.tau_us - o.width_us / 2, o.light);
  }
  return record::Plot("camera_latency_global_shutter",
                      "Global shutter: light collected vs flash time after the driver stamp",
                      record::Plot::Kind::scatter, "flash rise - stamp (us)", "mean light (DN)")
      .add(std::move(flashes));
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
    record.calibrate({.kind = "sensor_model",
                      .key = in.model,
                      .quantity = quantity,
                      .value = value,
                      .unit = "us",
                      .uncertainty = sigma});
  };
  const auto cal_quantile = [&](const std::string& quantity, const QuantileInterval& qi) {
    record.calibrate({.kind = "sensor_model",
                      .key = in.model,
                      .quantity = quantity,
                      .value = qi.value,
                      .unit = "us",
                      .uncertainty = qi.sigma(),
                      .ci95_low = qi.low,
                      .ci95_high = qi.high});
  };
  r["calibration"] = json::array();
  cal("exposure_us", in.exposure_us.value, in.exposure_us.sigma);
  cal("stamp_to_measure_us", in.stamp_to_measure_us.value, in.stamp_to_measure_us.sigma);
  cal_quantile("measure_to_arrival_p50_us", p50);
  cal_quantile("measure_to_arrival_p99_us", p99);
  cal_quantile("measure_to_arrival_p999_us", p999);
  if (in.rolling) {
    cal("line_time_us", in.line_time_us.value, in.line_time_us.sigma);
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
  record.add_plot(histogram_plot(sorted, arrival));
  record.add_plot(timing_plot(in));
}

}  // namespace timerig::procedures::camera_latency
