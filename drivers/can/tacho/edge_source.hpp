#pragma once
// Where the optical tachometer's photodiode edges come from: a capture input that stamps rising
// edges on the canonical clock. On a bench this is a rig input channel; the simulated stand-in
// below watches the sim wire that input would see.

#include <vector>

#include "core/time/timestamp.hpp"

namespace timerig::can::tacho {

class EdgeSource {
 public:
  virtual ~EdgeSource() = default;
  /// Rising edges captured since the last call, oldest first, in host time.
  virtual std::vector<HostTime> take_edges() = 0;
};

}  // namespace timerig::can::tacho
