#include <algorithm>
#include <cmath>

#include "procedures/clock_sync/steps.hpp"

namespace timerig::procedures::clock_sync {

namespace {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (values[hi] - values[lo]) * (pos - static_cast<double>(lo));
}

SyncSummary summarise(const std::vector<SyncSecond>& seconds, const std::vector<double>& reset_times,
                      const std::vector<std::pair<double, bool>>& convergence_changes, double band_sigmas,
                      double start_s) {
  SyncSummary s;
  s.seconds = seconds.size();
  std::vector<double> errors;
  for (const auto& [t, converged] : convergence_changes) {
    if (converged) {
      s.convergence_time_s = t - start_s;
      break;
    }
  }
  for (const auto& sec : seconds) {
    if (sec.converged && sec.truth_offset_us) {
      const double e = std::abs(sec.offset_us - *sec.truth_offset_us);
      errors.push_back(e);
      ++s.band_checked;
      if (e > band_sigmas * sec.uncertainty_us) {
        ++s.band_violations;
      }
      if (!sec.error_bound_us || e > *sec.error_bound_us) {
        ++s.bound_violations;
      }
    }
  }
  for (const double at : reset_times) {
    std::optional<double> back;
    for (const auto& [t, converged] : convergence_changes) {
      if (converged && t >= at) {
        back = t - at;
        break;
      }
    }
    s.reconvergence_s.push_back(back);
  }
  if (!errors.empty()) {
    s.p99_error_us = quantile(errors, 0.99);
    s.max_error_us = *std::max_element(errors.begin(), errors.end());
  }
  if (!seconds.empty()) {
    s.final = seconds.back();
  }
  return s;
}

}  // namespace

SyncSummary analyse(const Acquisition& a, const SyncOptions& options) {
  SyncSummary summary = summarise(a.seconds, a.reset_times, a.convergence_changes, options.band_sigmas, a.start_s);
  summary.exchanges = a.exchanges;
  summary.accepted = a.accepted;
  summary.rejected = a.rejected;
  summary.resets = a.resets;
  return summary;
}

}  // namespace timerig::procedures::clock_sync
