#pragma once
// Every reading carries both stamps (provenance) and both times:
//   source    - the stamp in the module's own clock, as it arrived
//   canonical - the same instant converted into host time through a clock model
//   measure   - when the world was in the state the value describes (exposure midpoint, fix epoch)
//   publish   - when the message carrying the value left its producer
// t_measure = t_publish - sum of stage latencies.

#include <optional>

#include "core/time/timestamp.hpp"

namespace timerig {

template <class Value, class SourceDomain>
struct StampedSample {
  Value value{};
  Timestamp<SourceDomain> source{};
  HostTime canonical{};
  HostTime measure{};
  HostTime publish{};
  /// One-sigma uncertainty of `canonical`, from the clock model at conversion time.
  Duration canonical_uncertainty{0};
  /// False until the clock model that produced `canonical` has converged.
  bool clock_converged = false;

  /// Latency from the instant measured to the message leaving: what a budget stage adds.
  [[nodiscard]] Duration age_at_publish() const { return publish - measure; }
};

}  // namespace timerig
