#include "procedures/camera_latency/timing_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace timerig::procedures::camera_latency {

namespace {
Estimate mean_of(const std::vector<double>& v) {
  Estimate e;
  if (v.empty()) {
    return e;
  }
  e.value = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (const double x : v) {
      ss += (x - e.value) * (x - e.value);
    }
    e.sigma = std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  }
  return e;
}
}  // namespace

std::optional<RollingFit> fit_rolling(const std::vector<FlashObservation>& obs, double centre_row) {
  std::vector<const FlashObservation*> used;
  for (const auto& o : obs) {
    if (!o.touches_edge && o.plateau > 0) {
      used.push_back(&o);
    }
  }
  if (used.size() < 8) {
    return std::nullopt;
  }
  const double n = static_cast<double>(used.size());
  double mr = 0.0;
  double mt = 0.0;
  for (const auto* o : used) {
    mr += o->centroid_row;
    mt += o->tau_us;
  }
  mr /= n;
  mt /= n;
  double sxx = 0.0;
  double sxy = 0.0;
  for (const auto* o : used) {
    sxx += (o->centroid_row - mr) * (o->centroid_row - mr);
    sxy += (o->centroid_row - mr) * (o->tau_us - mt);
  }
  if (sxx <= 0) {
    return std::nullopt;
  }
  const double slope = sxy / sxx;
  double ss = 0.0;
  for (const auto* o : used) {
    const double r = o->tau_us - (mt + slope * (o->centroid_row - mr));
    ss += r * r;
  }
  const double s2 = ss / std::max(1.0, n - 2.0);
  RollingFit fit;
  fit.used = static_cast<int>(used.size());
  fit.residual_us = std::sqrt(s2);
  fit.line_time_us = {slope, std::sqrt(s2 / sxx)};
  const double dr = centre_row - mr;
  fit.stamp_to_measure_us = {mt + slope * dr, std::sqrt(s2 / n + dr * dr * s2 / sxx)};
  std::vector<double> exposures;
  for (const auto* o : used) {
    exposures.push_back(slope * o->band_sum / o->plateau);
  }
  fit.exposure_us = mean_of(exposures);
  const double rel = fit.line_time_us.sigma / std::abs(slope);
  fit.exposure_us.sigma = std::hypot(fit.exposure_us.sigma, rel * fit.exposure_us.value);
  return fit;
}

double full_flash_light(const std::vector<FlashObservation>& obs) {
  double brightest = 0.0;
  for (const auto& o : obs) {
    brightest = std::max(brightest, o.light);
  }
  std::vector<double> top;
  for (const auto& o : obs) {
    if (o.light >= 0.9 * brightest) {
      top.push_back(o.light);
    }
  }
  if (top.empty()) {
    return 0.0;
  }
  std::nth_element(top.begin(), top.begin() + static_cast<std::ptrdiff_t>(top.size() / 2), top.end());
  return top[top.size() / 2];
}

std::optional<GlobalFit> fit_global(const std::vector<FlashObservation>& obs, double resolution_us) {
  const double full = full_flash_light(obs);
  if (full <= 0) {
    return std::nullopt;
  }
  constexpr double kFullFraction = 0.97;
  constexpr double kMinFraction = 0.03;
  double first_full = INFINITY;
  double last_full = -INFINITY;
  double width_us = 0.0;
  for (const auto& o : obs) {
    if (o.light / full >= kFullFraction) {
      const double rise = o.tau_us - o.width_us / 2;
      first_full = std::min(first_full, rise);
      last_full = std::max(last_full, rise);
      width_us = o.width_us;
    }
  }
  if (!std::isfinite(first_full)) {
    return std::nullopt;
  }
  const double mid = 0.5 * (first_full + last_full + width_us);
  std::vector<double> starts;
  std::vector<double> ends;
  std::vector<double> line_times;
  for (const auto& o : obs) {
    const double f = o.light / full;
    if (f <= kMinFraction || f >= kFullFraction) {
      continue;
    }
    const double rise = o.tau_us - o.width_us / 2;
    const double slope_fraction = o.row_slope / full;
    if (rise + o.width_us / 2 < mid) {
      starts.push_back(rise + o.width_us * (1.0 - f));
      line_times.push_back(-slope_fraction * o.width_us);
    } else {
      ends.push_back(rise + f * o.width_us);
      line_times.push_back(slope_fraction * o.width_us);
    }
  }
  GlobalFit fit;
  fit.start_edges = static_cast<int>(starts.size());
  fit.end_edges = static_cast<int>(ends.size());
  // Without a straddling flash an edge is only bracketed: the first fully lit flash bounds it.
  // One straddling flash gives an edge without a spread: keep the bracketing uncertainty for it.
  const double bracket = resolution_us / std::sqrt(12.0);
  Estimate start = starts.empty() ? Estimate{first_full, bracket} : mean_of(starts);
  Estimate end = ends.empty() ? Estimate{last_full + width_us, bracket} : mean_of(ends);
  if (starts.size() == 1) {
    start.sigma = bracket;
  }
  if (ends.size() == 1) {
    end.sigma = bracket;
  }
  fit.start_us = start;
  fit.exposure_us = {end.value - start.value, std::hypot(start.sigma, end.sigma)};
  fit.stamp_to_measure_us = {0.5 * (start.value + end.value), 0.5 * std::hypot(start.sigma, end.sigma)};
  fit.line_time_us = line_times.size() >= 2 ? mean_of(line_times) : Estimate{0.0, resolution_us};
  return fit;
}

}  // namespace timerig::procedures::camera_latency
