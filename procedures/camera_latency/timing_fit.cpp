#include "procedures/camera_latency/timing_fit.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>

namespace timerig::procedures::camera_latency {

namespace {
/// t(0.975, dof) / 1.96: how much wider than a normal interval a 95 % one must be when the sigma
/// itself comes from `dof` degrees of freedom of scatter. A few straddling flashes or bands cannot
/// pin their own spread down.
double student_t_over_normal(double dof) {
  static constexpr double kT975[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                     2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                     2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  constexpr double kZ = 1.959964;
  if (dof < 1) {
    return kT975[0] / kZ;
  }
  const auto k = static_cast<std::size_t>(dof);
  if (k <= std::size(kT975)) {
    return kT975[k - 1] / kZ;
  }
  return 1.0 + 2.37 / (kZ * dof);  // Cornish-Fisher: z + (z^3 + z) / (4 dof)
}

/// The mean and its one sigma, widened for the few degrees of freedom of its own scatter.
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
    e.sigma = student_t_over_normal(static_cast<double>(v.size() - 1)) *
              std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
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
  const double t = student_t_over_normal(n - 2.0);
  RollingFit fit;
  fit.used = static_cast<int>(used.size());
  fit.residual_us = std::sqrt(s2);
  fit.line_time_us = {slope, t * std::sqrt(s2 / sxx)};
  const double dr = centre_row - mr;
  const double shared = shared_sigma_us(obs);
  // From the scatter about the line (n - 2 degrees of freedom), then the error every flash shares.
  fit.stamp_to_measure_us = {mt + slope * dr, std::hypot(t * std::sqrt(s2 / n + dr * dr * s2 / sxx), shared)};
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

std::optional<GlobalFit> fit_global(const std::vector<FlashObservation>& obs, const FlashPhases& phases) {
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
  for (const auto& o : obs) {
    const double f = o.light / full;
    if (f <= kMinFraction || f >= kFullFraction) {
      continue;
    }
    const double rise = o.tau_us - o.width_us / 2;
    if (rise + o.width_us / 2 < mid) {
      starts.push_back(rise + o.width_us * (1.0 - f));
    } else {
      ends.push_back(rise + f * o.width_us);
    }
  }
  // The fired flash rises nearest an edge, on the same period as the exposure (centred on it).
  const auto wrapped = [&](double r) {
    const double lo = mid - phases.period_us / 2;
    return phases.period_us > 0 ? r - phases.period_us * std::floor((r - lo) / phases.period_us) : r;
  };
  const auto nearest_below = [&](double at) {
    double best = mid - phases.period_us / 2;
    for (const double r : phases.rise_us) {
      const double w = wrapped(r);
      if (w < at - 1e-6) {
        best = std::max(best, w);
      }
    }
    return best;
  };
  const auto nearest_above = [&](double at) {
    double best = mid + phases.period_us / 2;
    for (const double r : phases.rise_us) {
      const double w = wrapped(r);
      if (w > at + 1e-6) {
        best = std::min(best, w);
      }
    }
    return best;
  };
  GlobalFit fit;
  fit.start_edges = static_cast<int>(starts.size());
  fit.end_edges = static_cast<int>(ends.size());
  // Without a straddling flash an edge is only bracketed: by the first fully lit flash and the
  // flash fired just before it, which lit nothing (the same on the end side). One straddling flash
  // places its edge within its width, with no spread to judge by.
  const auto edge = [&](const std::vector<double>& straddles, double lo, double hi, double& range_lo,
                        double& range_hi) {
    Estimate e = mean_of(straddles);
    if (straddles.empty()) {
      e = {0.5 * (lo + hi), (hi - lo) / std::sqrt(12.0)};
      range_lo = lo;
      range_hi = hi;
      return e;
    }
    if (straddles.size() == 1) {
      e.sigma = width_us / std::sqrt(12.0);
    }
    range_lo = e.value - 3 * e.sigma;
    range_hi = e.value + 3 * e.sigma;
    return e;
  };
  const double end_lo = last_full + width_us;
  const Estimate start = edge(starts, std::min(nearest_below(first_full) + width_us, first_full), first_full,
                              fit.start_range_us[0], fit.start_range_us[1]);
  const Estimate end =
      edge(ends, end_lo, std::max(end_lo, nearest_above(last_full)), fit.end_range_us[0], fit.end_range_us[1]);
  const double shared = shared_sigma_us(obs);
  fit.start_us = {start.value, std::hypot(start.sigma, shared)};
  fit.exposure_us = {end.value - start.value, std::hypot(start.sigma, end.sigma)};
  fit.stamp_to_measure_us = {0.5 * (start.value + end.value),
                             std::hypot(0.5 * std::hypot(start.sigma, end.sigma), shared)};
  return fit;
}

double shared_sigma_us(const std::vector<FlashObservation>& obs) {
  if (obs.empty()) {
    return 0.0;
  }
  double ss = 0.0;
  for (const auto& o : obs) {
    ss += o.shared_sigma_us * o.shared_sigma_us;
  }
  return std::sqrt(ss / static_cast<double>(obs.size()));
}

}  // namespace timerig::procedures::camera_latency
