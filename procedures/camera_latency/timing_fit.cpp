#include "procedures/camera_latency/timing_fit.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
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

/// The fully lit rows of a rolling-shutter band: those whose exposure window holds the whole flash,
/// within (E - w) / 2L of the centroid row, less half a row so that no partly lit row gets in (the
/// centroid is good to a small fraction of a row). `count` 0: no such row (an exposure barely
/// longer than the flash).
struct FullRows {
  double light = 0.0;     ///< their mean light, DN
  std::size_t first = 0;  ///< index into FlashObservation::rows
  std::size_t count = 0;
};

/// `ends[j] - starts[i]` over pairs (i, j) taken nearest in firing time first, each straddle in
/// one pair at most and no two pairs over overlapping spans of time: pairs over disjoint spans see
/// separate stretches of the LED clock model's wander, so their errors are independent and their
/// scatter shows them. Straddles left without a partner are left out.
std::vector<double> time_matched_differences(const std::vector<double>& starts, const std::vector<double>& start_t,
                                             const std::vector<double>& ends, const std::vector<double>& end_t) {
  struct Candidate {
    double gap;
    std::size_t i;
    std::size_t j;
  };
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    for (std::size_t j = 0; j < ends.size(); ++j) {
      candidates.push_back({std::abs(end_t[j] - start_t[i]), i, j});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.gap < b.gap; });
  std::vector<bool> used_start(starts.size(), false);
  std::vector<bool> used_end(ends.size(), false);
  std::vector<std::array<double, 2>> spans;
  std::vector<double> out;
  for (const auto& c : candidates) {
    if (used_start[c.i] || used_end[c.j]) {
      continue;
    }
    const double lo = std::min(start_t[c.i], end_t[c.j]);
    const double hi = std::max(start_t[c.i], end_t[c.j]);
    const bool overlaps = std::any_of(spans.begin(), spans.end(), [&](const std::array<double, 2>& s) {
      return std::max(lo, s[0]) < std::min(hi, s[1]);
    });
    if (overlaps) {
      continue;
    }
    used_start[c.i] = true;
    used_end[c.j] = true;
    spans.push_back({lo, hi});
    out.push_back(ends[c.j] - starts[c.i]);
  }
  return out;
}

FullRows full_rows(const FlashObservation& o, double exposure_us, double line_time_us) {
  const double half = (exposure_us - o.width_us) / (2.0 * line_time_us) - 0.5;
  FullRows out;
  double sum = 0.0;
  for (std::size_t i = 0; i < o.rows.size(); ++i) {
    if (std::abs(static_cast<double>(o.rows_first) + static_cast<double>(i) - o.centroid_row) <= half) {
      out.first = out.count == 0 ? i : out.first;
      out.count += 1;
      sum += o.rows[i];
    }
  }
  out.light = out.count > 0 ? sum / static_cast<double>(out.count) : 0.0;
  return out;
}
}  // namespace

std::optional<RollingFit> fit_rolling(const std::vector<FlashObservation>& obs, double centre_row,
                                      double dark_row_sigma_dn) {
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
  // A fully lit row's light: the mean of the rows that held the whole flash, placed by a first
  // exposure from the band's peak-relative plateau (its error, well under a per cent, moves that
  // span by far less than the half-row guard). The peak-relative plateau itself is no estimate to
  // divide by: the median of the rows at >= 90 % of the peak takes in the top rows of the band's
  // sloped edges (w / L rows each side), which collected only part of the flash, and for an even
  // count of rows it is the upper of the two middle ones; each pulls it by up to ~1e-3 of the
  // light, depending on how many rows the plateau and the edges hold -- the same way for every
  // flash of a run, so the exposure was off by more than the flashes' scatter showed. The mean of
  // the rows known to be fully lit has neither error (and a smaller scatter than a median).
  std::vector<double> exposures;
  for (const auto* o : used) {
    exposures.push_back(slope * o->band_sum / o->plateau);
  }
  const double coarse = mean_of(exposures).value;
  std::vector<FullRows> full(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) {
    full[i] = full_rows(*used[i], coarse, slope);
    exposures[i] = slope * used[i]->band_sum / (full[i].count > 0 ? full[i].light : used[i]->plateau);
  }
  fit.exposure_us = mean_of(exposures);
  // The dark profile subtracted from every frame is the mean of a few dark frames; its error in a
  // row is the same in every band that covers the row, so the flashes' scatter does not show it and
  // their mean averages it only over the rows the bands spread across. To first order it moves a
  // flash's exposure by E_i (sum of the band's row errors / band_sum - mean of the fully lit rows'
  // errors / their light), and the mean exposure by sum_r c_r d_r with c_r the flashes' summed
  // weights of row r: a sigma of dark_row_sigma * |c|.
  std::map<long, double> weight;
  const double inv_n = 1.0 / static_cast<double>(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) {
    const auto& o = *used[i];
    for (std::size_t k = 0; k < o.rows.size(); ++k) {
      weight[o.rows_first + static_cast<long>(k)] += inv_n * exposures[i] / o.band_sum;
    }
    for (std::size_t k = full[i].first; k < full[i].first + full[i].count; ++k) {
      weight[o.rows_first + static_cast<long>(k)] -=
          inv_n * exposures[i] / (static_cast<double>(full[i].count) * full[i].light);
    }
  }
  double ww = 0.0;
  for (const auto& [row, c] : weight) {
    ww += c * c;
  }
  const double dark = dark_row_sigma_dn * std::sqrt(ww);
  // The line time scales every flash's exposure alike.
  const double rel = fit.line_time_us.sigma / std::abs(slope);
  fit.exposure_us.sigma = std::hypot(fit.exposure_us.sigma, dark, rel * fit.exposure_us.value);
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
  std::vector<double> start_times;
  std::vector<double> end_times;
  for (const auto& o : obs) {
    const double f = o.light / full;
    if (f <= kMinFraction || f >= kFullFraction) {
      continue;
    }
    const double rise = o.tau_us - o.width_us / 2;
    if (rise + o.width_us / 2 < mid) {
      starts.push_back(rise + o.width_us * (1.0 - f));
      start_times.push_back(o.time_us);
    } else {
      ends.push_back(rise + f * o.width_us);
      end_times.push_back(o.time_us);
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
  // A shared error that wanders does not cancel from that difference of means: it keeps the
  // difference between the error's means over the two sets' firing times, which need not be the
  // same (a rig's sync moves by ~1 us over the seconds between two stretches of flashes), and the
  // scatter within each set, fired over a short while, does not show it. An end straddle less the
  // start straddle fired nearest it in time carries only the wander over their gap; the pairs
  // share no flash and no span of time, so the scatter of their differences gives the sigma of
  // their mean, that wander included.
  if (shared > 0) {
    const std::vector<double> d = time_matched_differences(starts, start_times, ends, end_times);
    if (d.size() >= 2) {
      fit.exposure_us = mean_of(d);
    }
  }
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
