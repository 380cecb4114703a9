#pragma once
// A simulated GPS receiver: drives the PPS wire (sim::kGpsPpsLine) and the rig input it is wired to
// with one pulse per GPS second, as a real receiver would:
//  - each pulse leaves on the receiver's own clock tick, so it lands up to one tick late: a sawtooth
//    "quantization error" that the receiver reports ahead of the pulse (u-blox TIM-TP qErr style);
//  - electrical/propagation jitter on top (`jitter_ns`, normal), which nobody reports;
//  - pulses missing at chosen GPS seconds and spurious pulses at chosen times.
//
// Bench section:
//   pps: {driver: mock, rig_channel: 0, mock: {jitter_ns: 50, missed_at_s: [37], spurious_at_s: [81.4],
//         pulse_width_ms: 100, quantization: {tick_ns: 20.83, receiver_drift_ppm: 0.7},
//         host: {latency_ns: 2000, jitter_ns: 500}}}
// Ground truth (every pulse's true time and kind) is kept for tests and never handed to estimators.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/config/config_node.hpp"
#include "core/sim/sim_world.hpp"
#include "core/time/timestamp.hpp"

namespace timerig::drivers {

struct MockGpsParams {
  double jitter_ns = 0.0;
  std::vector<double> missed_at_s;    ///< GPS seconds whose pulse never comes
  std::vector<double> spurious_at_s;  ///< times of extra pulses (seconds of sim time)
  double pulse_width_ms = 100.0;
  /// Receiver clock tick the pulse is quantized to (0 = no quantization, nothing reported).
  double quantization_tick_ns = 0.0;
  double receiver_drift_ppm = 0.0;
  /// The host observer (/dev/pps on a serial DCD or GPIO interrupt): latency and its jitter.
  double host_latency_ns = 2000.0;
  double host_jitter_ns = 500.0;
  /// The rig input channel the PPS wire is also routed to (-1: not wired).
  int rig_channel = -1;

  /// Reads the `pps:` section (driver: mock).
  static MockGpsParams parse(const config::ConfigNode& section);
};

/// The receiver's report of the quantization error of the pulse at a GPS second.
struct QuantizationReport {
  GpsTime pulse;      ///< the whole GPS second the pulse marks
  Duration error{0};  ///< emitted - ideal: subtract from a stamp of that pulse
  HostTime received;  ///< when the host got the report (it precedes its pulse)
};

struct TruthPulse {
  SimTime at;
  bool spurious = false;
  std::int64_t gps_second = 0;  ///< for a spurious pulse: the second it falls in
};

class MockGps {
 public:
  MockGps(sim::SimWorld& world, MockGpsParams params);
  /// Schedules every pulse from the next whole second up to `until`.
  void run_until(SimTime until);

  [[nodiscard]] const MockGpsParams& params() const { return params_; }
  [[nodiscard]] bool reports_quantization() const { return params_.quantization_tick_ns > 0; }
  /// Reports issued since the last call (each before its pulse).
  std::vector<QuantizationReport> take_quantization_reports();
  /// Ground truth for tests.
  [[nodiscard]] const std::vector<TruthPulse>& truth() const { return truth_; }
  /// GPS time at a true instant: GPS seconds count from sim time 0 in this world.
  [[nodiscard]] static GpsTime gps_time_at(SimTime t) { return GpsTime::from_ns(t.ns()); }

 private:
  void emit(SimTime at);
  [[nodiscard]] bool is_missed(std::int64_t second) const;
  [[nodiscard]] double quantization_error_ns(std::int64_t second) const;

  sim::SimWorld& world_;
  MockGpsParams params_;
  sim::Rng rng_;
  double tick_phase_ns_ = 0.0;
  std::int64_t next_second_ = 1;
  std::size_t next_spurious_ = 0;
  std::vector<double> spurious_sorted_;
  std::vector<QuantizationReport> reports_;
  std::vector<TruthPulse> truth_;
};

}  // namespace timerig::drivers
