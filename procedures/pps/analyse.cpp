#include <algorithm>
#include <cmath>
#include <map>

#include "drivers/edges/edge_input_registry.hpp"
#include "procedures/pps/steps.hpp"

namespace timerig::procedures::pps {

using nlohmann::json;

namespace {

template <class Edge>
std::vector<Edge> rising(const std::vector<Edge>& edges) {
  std::vector<Edge> out;
  std::copy_if(edges.begin(), edges.end(), std::back_inserter(out),
               [](const Edge& e) { return e.polarity == drivers::Polarity::rising; });
  return out;
}

/// Of the pulses the guard counts as missed, takes out those the observer itself lost: between two
/// accepted pulses, edges whose sequence numbers never arrived (a rig's edge report lost on its
/// link). Those pulses were sent; counting them as the source's missed pulses would blame the GPS.
/// `stamps` are what the train was analysed from, `sequences` the observer's numbers of the same
/// edges. Returns how many were taken out.
std::uint64_t take_out_observer_losses(PulseTrainResult& r, const std::vector<std::int64_t>& stamps,
                                       const std::vector<std::uint64_t>& sequences) {
  std::map<std::int64_t, std::size_t> position;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    position.emplace(stamps[i], i);
  }
  std::uint64_t lost = 0;
  for (std::size_t k = 1; k < r.pulses.size(); ++k) {
    const auto& a = r.pulses[k - 1];
    const auto& b = r.pulses[k];
    const auto missed = static_cast<std::uint64_t>(b.index - a.index - 1);
    if (missed == 0) {
      continue;
    }
    const std::size_t pa = position.at(a.stamp_ns);
    const std::size_t pb = position.at(b.stamp_ns);
    const std::uint64_t numbered = sequences[pb] > sequences[pa] ? sequences[pb] - sequences[pa] - 1 : 0;
    const std::uint64_t received = pb > pa ? pb - pa - 1 : 0;
    lost += std::min(missed, numbered > received ? numbered - received : 0);
  }
  r.missed -= std::min(r.missed, lost);
  return lost;
}

/// The quantization error reported for the pulse that arrived at host time `h`, if any: the
/// latest report received within the second before the edge.
std::optional<Duration> qerr_for(const std::vector<drivers::QuantizationReport>& reports, HostTime h) {
  std::optional<Duration> found;
  for (const auto& r : reports) {
    if (r.received <= h && h - r.received < seconds(1)) {
      found = r.error;
    }
  }
  return found;
}

}  // namespace

/// Each observer's pulse train (quantization-corrected where the receiver reports its error) and,
/// with a rig, the sync truth check. Throws BadInput when there are too few pulses to analyse.
HostStampLatency declared_host_latency(const config::DeviceConfig& pps) {
  const auto declared = drivers::edge_declared_latency(pps);
  return {declared.latency, declared.sigma};
}

std::vector<SourceAnalysis> analyse_sources(const Acquired& a, const PpsOptions& options,
                                            const HostStampLatency& host_latency,
                                            std::optional<TruthCheckResult>& truth) {
  std::vector<SourceAnalysis> sources;
  const auto host_rising = rising(a.host_edges);
  const auto rig_rising = rising(a.rig_edges);
  if (a.has_rig) {
    truth = run_truth_check(a.estimates, rig_rising, host_latency);
  }
  // Host observer: each edge's reported quantization error found by arrival order.
  {
    SourceAnalysis s{a.host_name, "host", {}, std::nullopt, a.host_lost, 0};
    std::vector<std::int64_t> stamps;
    std::vector<std::int64_t> corrected;
    bool all_reported = a.reports_quantization;
    for (const auto& e : host_rising) {
      stamps.push_back(e.canonical.ns());
      const auto q = qerr_for(a.reports, e.canonical);
      corrected.push_back(e.canonical.ns() - (q ? q->count() : 0));
    }
    s.raw = analyse_pulse_train(stamps, options.guard, options.adev_taus_s);
    if (all_reported) {
      s.corrected = analyse_pulse_train(corrected, options.guard, options.adev_taus_s);
    }
    sources.push_back(std::move(s));
  }
  if (a.has_rig) {
    SourceAnalysis s{a.rig_name, "rig", {}, std::nullopt, a.rig_lost, 0};
    std::vector<std::int64_t> stamps;
    std::vector<std::uint64_t> sequences;
    for (const auto& e : rig_rising) {
      stamps.push_back(e.source.ns());
      sequences.push_back(e.sequence);
    }
    s.raw = analyse_pulse_train(stamps, options.guard, options.adev_taus_s);
    s.pulses_lost = take_out_observer_losses(s.raw, stamps, sequences);
    if (a.reports_quantization && a.final_model) {
      // A rig edge finds its report through the host time the converged estimate maps it to;
      // the estimate is good to far better than the half second between report and pulse.
      std::vector<std::int64_t> corrected;
      for (const auto& e : rig_rising) {
        const auto q = qerr_for(a.reports, a.final_model->invert(e.source));
        corrected.push_back(e.source.ns() - (q ? q->count() : 0));
      }
      s.corrected = analyse_pulse_train(corrected, options.guard, options.adev_taus_s);
      take_out_observer_losses(*s.corrected, corrected, sequences);
    }
    sources.push_back(std::move(s));
  }
  return sources;
}

}  // namespace timerig::procedures::pps
