#pragma once
// The trigger -> exposure-start delay from each matched frame's delay: two quantities, each with
// its own uncertainty. The delay is the mean, known to sd / sqrt(n); the jitter is the spread of
// single frames about it (sd), known to about sd / sqrt(2 (n - 1)). A budget needs both: the delay
// to correct by, the jitter as what no correction removes.

#include <vector>

namespace timerig::procedures::trigger_sync {

struct TriggerDelay {
  double mean_ns = 0;
  double mean_sigma_ns = 0;  ///< one sigma of the mean
  double jitter_ns = 0;      ///< sample standard deviation
  double jitter_sigma_ns = 0;
  std::size_t n = 0;
};

/// Needs at least one delay; with one, both sigmas are 0.
TriggerDelay estimate_trigger_delay(const std::vector<double>& delays_ns);

}  // namespace timerig::procedures::trigger_sync
