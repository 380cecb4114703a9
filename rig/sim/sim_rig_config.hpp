#pragma once
// Ground truth of a simulated rig, from the bench's `rig: {driver: sim, mock: {...}}` section:
//
//   rig:
//     driver: sim
//     serial: SIM-RIG-0001
//     mock:
//       offset_s: 12.5          # rig time - host time at host time 0
//       drift_ppm: 23.0         # oscillator frequency error
//       random_walk_ppm: 0.002  # frequency noise, ppm per sqrt(s)
//       timer_hz: 1000000       # capture/compare timer rate (stamp resolution); 1 kHz .. 200 MHz
//       boot_at_s: 0            # the rig powers up then (silent before)
//       reset_at_s: [300]       # resets: the counter restarts at 0, the boot counter increments
//       unplug_at_s: 42         # the link goes away for good then (a cable pulled mid-run)
//       link: {latency_us: 400, jitter_us: 200, spike_prob: 0.03, spike_ms: [20, 50],
//              asymmetry_us: 0, loss_prob: 0.005, corrupt_prob: 0.002,
//              spike_burst: {at_s: 200, duration_s: 60, spike_prob: 0.3},   # optional
//              rx_latency_timer_ms: 16}                                    # optional
//
// Every key is checked with file:line:key errors; unknown keys are errors too.

#include <optional>
#include <string>
#include <vector>

#include "core/config/config_node.hpp"
#include "core/sim/oscillator.hpp"

namespace timerig::rig::sim_port {

struct SimLinkParams {
  double latency_us = 400.0;  ///< one-way base latency
  double jitter_us = 0.0;     ///< mean of the non-negative (exponential) queueing delay, per direction
  double spike_prob = 0.0;    ///< chance that one direction of one message is delayed by a spike
  double spike_min_ms = 20.0;
  double spike_max_ms = 50.0;
  double asymmetry_us = 0.0;  ///< extra one-way delay host -> rig (negative: rig -> host is slower)
  double loss_prob = 0.0;     ///< chance that a message is lost, per direction
  double corrupt_prob = 0.0;  ///< chance that one byte of a message is flipped, per direction
  /// A USB-UART bridge between rig and host: it forwards rig -> host bytes only when its latency
  /// timer expires (every this many ms, 16 on common bridges), so each reply waits for the next
  /// expiry. 0: no bridge (a USB device link).
  double rx_latency_timer_ms = 0.0;
  /// Optional `spike_burst: {at_s, duration_s, spike_prob}`: a stretch of time with more spikes.
  struct SpikeBurst {
    double at_s = 0.0;
    double duration_s = 0.0;
    double spike_prob = 0.0;
  };
  std::optional<SpikeBurst> spike_burst;
  /// The spike probability in force at host time `t_s`.
  [[nodiscard]] double spike_prob_at(double t_s) const {
    if (spike_burst && t_s >= spike_burst->at_s && t_s < spike_burst->at_s + spike_burst->duration_s) {
      return spike_burst->spike_prob;
    }
    return spike_prob;
  }
};

struct SimRigParams {
  std::string serial = "SIM-RIG-0001";
  sim::OscillatorParams oscillator;
  /// Rate of the free-running capture/compare timer: its tick is the stamps' resolution. The
  /// 32-bit counter wraps every 2^32 / timer_hz seconds; the firmware extends it.
  std::uint32_t timer_hz = 1000000;
  double boot_at_s = 0.0;
  std::vector<double> reset_at_s;
  std::optional<double> unplug_at_s;
  SimLinkParams link;

  /// Reads the whole `rig:` section (driver, serial, mock, ...). `extra_keys` are keys of the
  /// section that other layers read (the host driver's own settings).
  static SimRigParams parse(const config::ConfigNode& rig_section, const std::vector<std::string>& extra_keys = {});
};

}  // namespace timerig::rig::sim_port
