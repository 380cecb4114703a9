#pragma once
// A receiver that reports each pulse's quantization error ahead of the pulse (u-blox TIM-TP qErr
// style): the pulse leaves on the receiver's own clock tick, up to one tick late, and the receiver
// says by how much, so a stamp of that pulse can be corrected.

#include <vector>

#include "core/time/timestamp.hpp"

namespace timerig::drivers {

/// The receiver's report of the quantization error of the pulse at a GPS second.
struct QuantizationReport {
  GpsTime pulse;      ///< the whole GPS second the pulse marks
  Duration error{0};  ///< emitted - ideal: subtract from a stamp of that pulse
  HostTime received;  ///< when the host got the report (it precedes its pulse)
};

class QuantizationReporter {
 public:
  virtual ~QuantizationReporter() = default;
  /// Whether this receiver reports its quantization at all.
  [[nodiscard]] virtual bool reports_quantization() const = 0;
  /// Reports received since the last call (each before its pulse).
  virtual std::vector<QuantizationReport> take_quantization_reports() = 0;
};

}  // namespace timerig::drivers
