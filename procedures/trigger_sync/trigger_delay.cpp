#include "procedures/trigger_sync/trigger_delay.hpp"

#include <cmath>

namespace timerig::procedures::trigger_sync {

TriggerDelay estimate_trigger_delay(const std::vector<double>& delays_ns) {
  TriggerDelay d;
  d.n = delays_ns.size();
  if (d.n == 0) {
    return d;
  }
  const auto n = static_cast<double>(d.n);
  for (const double v : delays_ns) {
    d.mean_ns += v / n;
  }
  if (d.n < 2) {
    return d;
  }
  double ss = 0;
  for (const double v : delays_ns) {
    ss += (v - d.mean_ns) * (v - d.mean_ns);
  }
  d.jitter_ns = std::sqrt(ss / (n - 1));
  d.mean_sigma_ns = d.jitter_ns / std::sqrt(n);
  d.jitter_sigma_ns = d.jitter_ns / std::sqrt(2 * (n - 1));
  return d;
}

}  // namespace timerig::procedures::trigger_sync
