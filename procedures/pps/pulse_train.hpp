#pragma once
// Analysis of a train of once-per-second pulses stamped in one clock:
//  - a pulse-rate guard (in the manner of PX4's PPS capture): an edge is a pulse only if it falls a
//    whole number of periods after the last accepted pulse, within a tolerance; whole extra periods
//    are missed pulses, anything else is a spurious edge. Neither is ever averaged into the results;
//  - a least-squares line through (pulse index, stamp): the period in the observer's clock, hence the
//    observer's frequency offset against the pulse source, and the residuals: the jitter;
//  - overlapping Allan deviation of the observer's clock from the phase (time-error) series, with
//    missing pulses left as gaps rather than filled.
// Stamps are nanoseconds of the observer's clock; the caller keeps track of which clock that is.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/stats/latency_histogram.hpp"

namespace timerig::procedures::pps {

struct PulseGuard {
  double nominal_period_ns = 1e9;
  /// Accepted deviation from a whole number of periods, plus `max_rate_ppm` of the elapsed time.
  double tolerance_ns = 1e6;
  double max_rate_ppm = 200.0;
};

struct AcceptedPulse {
  std::int64_t index = 0;  ///< whole periods since the first accepted pulse
  std::int64_t stamp_ns = 0;
  std::optional<std::int64_t> label;  ///< an outside name for the pulse (its GPS second), if known
};

struct AllanPoint {
  double tau_s = 0.0;
  double adev = 0.0;      ///< fractional frequency (dimensionless)
  std::size_t terms = 0;  ///< second differences that went into it
};

struct PulseTrainResult {
  std::vector<AcceptedPulse> pulses;
  std::vector<std::int64_t> spurious_stamps_ns;
  std::uint64_t missed = 0;
  std::uint64_t spurious = 0;
  double period_ns = 0.0;
  double period_sigma_ns = 0.0;
  double frequency_offset_ppm = 0.0;   ///< (period / nominal - 1), in ppm
  std::vector<double> residuals_ns;    ///< per accepted pulse, same order
  stats::LatencyHistogram abs_jitter;  ///< |residual| in ns
  double jitter_rms_ns = 0.0;
  std::vector<AllanPoint> adev;
};

/// Splits edges (stamp order) into pulses, missed and spurious, per the guard.
void apply_guard(const std::vector<std::int64_t>& stamps_ns, const PulseGuard& guard, PulseTrainResult& out);

/// Fits the period and fills residuals, jitter and ADEV at the requested averaging times (whole
/// multiples of the period). Needs at least 3 pulses; throws BadInput otherwise.
void fit_pulses(const PulseGuard& guard, const std::vector<double>& taus_s, PulseTrainResult& out);

PulseTrainResult analyse_pulse_train(const std::vector<std::int64_t>& stamps_ns, const PulseGuard& guard,
                                     const std::vector<double>& taus_s);

/// Overlapping Allan deviation at tau = m periods from a phase series x (seconds) on a regular grid
/// with gaps (nullopt): only second differences whose three points all exist count.
AllanPoint overlapping_adev(const std::vector<std::optional<double>>& phase_s, double period_s, std::size_t m);

}  // namespace timerig::procedures::pps
