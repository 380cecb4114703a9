#pragma once
// The edge-input capability's backends by name (edge_input_backends.cpp lists them, one line
// each): what stamps the bench's `pps:` line on the host.
//
//   pps: {driver: rfc2783, device: /dev/pps0, edges: assert|clear|both, assert_is_rising: true}
//   pps: {driver: gpiod, chip: gpiochip0, line: 17, debounce_us: 0, kernel_stamps: monotonic|realtime}
//   pps: {driver: mock, mock: {...}}          a simulated GPS receiver and host stamper (mock_gps.hpp)
//
// Every driver also takes `rig_channel: N`: the same wire goes to rig input N (edge_rig_channel),
// and `host_latency_us` / `host_latency_sigma_us`: how late the host stamps an edge, a declared
// property of the bench (edge_declared_latency).

#include <memory>
#include <string>
#include <vector>

#include "core/config/backend_registry.hpp"
#include "drivers/device_context.hpp"
#include "drivers/edges/edge.hpp"
#include "drivers/edges/quantization.hpp"

namespace timerig::drivers {

/// A host edge input as a backend opened it.
struct EdgeInput {
  std::unique_ptr<HostEdgeSource> edges;
  /// The receiver's quantization reports, where the source has a receiver that sends them (else null).
  std::unique_ptr<QuantizationReporter> receiver;
  std::string model;  ///< what the source is, for a record's subject ("mock-gps", "rfc2783", "gpiod")
  std::string unit;   ///< which one ("/dev/pps0", "gpiochip0:17")
};

using EdgeInputRegistry = config::BackendRegistry<Opened<EdgeInput>, DeviceContext>;
using EdgeInputBackend = EdgeInputRegistry::Entry;

/// Every edge-input backend (edge_input_backends.cpp).
const EdgeInputRegistry& edge_input_registry();

EdgeInputBackend mock_pps_backend();
EdgeInputBackend rfc2783_edge_input_backend();
EdgeInputBackend gpiod_edge_input_backend();

/// The rig input the section's wire also goes to (`rig_channel: N`), or -1.
inline int edge_rig_channel(const config::DeviceConfig& section) {
  return static_cast<int>(section.node.integer_or("rig_channel", -1, config::Range::between(-1, 63)));
}

/// How late the host stamps an edge of this section, as the bench declares it.
struct DeclaredStampLatency {
  Duration latency{0};
  Duration sigma{0};
};

/// `host_latency_us` (default 0) and its one sigma `host_latency_sigma_us` (default half the latency).
inline DeclaredStampLatency edge_declared_latency(const config::DeviceConfig& section) {
  const double latency_us = section.node.number_or("host_latency_us", 0.0, config::Range::non_negative());
  const double sigma_us =
      section.node.number_or("host_latency_sigma_us", latency_us / 2.0, config::Range::non_negative());
  return {from_microseconds(latency_us), from_microseconds(sigma_us)};
}

/// The keys every edge-input section takes besides its driver's own.
inline const std::vector<std::string>& edge_section_keys() {
  static const std::vector<std::string> keys = {"driver", "rig_channel", "host_latency_us", "host_latency_sigma_us"};
  return keys;
}

}  // namespace timerig::drivers
