#pragma once
// `timerig pps`: characterizes the PPS edges every observer on the bench sees (the host's /dev/pps
// or a gpiod line, or their simulated stand-in, and the bench rig's input capture when the PPS is
// wired to it, through the rig's own host driver and clock sync), measures the
// rig oscillator against GPS (frequency offset and Allan deviation), and runs the sync truth check
// (ping-pong estimator against the PPS-derived true offset, revealing the link asymmetry).

#include <string>
#include <vector>

#include "core/record/record.hpp"
#include "procedures/pps/pulse_train.hpp"
#include "session/session.hpp"

namespace timerig::pps {

struct PpsOptions {
  Duration duration = seconds(600);
  /// Apply the measured asymmetry as a correction and report the corrected residuals as well.
  bool apply_asymmetry = false;
  PulseGuard guard;
  /// The ping-pong estimator under test: one of rig::kEstimatorKinds.
  std::string estimator = "robust";
  std::vector<double> adev_taus_s = {1, 2, 5, 10, 20, 50, 100};
};

record::Record run_pps(Session& session, const PpsOptions& options);

}  // namespace timerig::pps
