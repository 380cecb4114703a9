#pragma once
// The steps of `timerig pps`, in the order run() takes them: acquire (every observer's edges, the
// receiver's quantization reports, the rig's sync estimates at each host edge), analyse (each
// observer's pulse train, the sync truth check), record (measurements, results, the rig unit's
// oscillator, plots).

#include <optional>
#include <string>
#include <vector>

#include "core/record/record.hpp"
#include "drivers/edges/edge.hpp"
#include "drivers/edges/quantization.hpp"
#include "procedures/pps/pps_procedure.hpp"
#include "procedures/pps/pulse_train.hpp"
#include "procedures/pps/sync_truth_check.hpp"
#include "session/session.hpp"

namespace timerig::procedures::pps {

/// Everything acquired during the run, before any analysis.
struct Acquired {
  std::string host_name;
  std::vector<drivers::HostEdge> host_edges;
  drivers::EdgeLosses host_lost;
  std::string rig_name;
  std::vector<drivers::RigEdge> rig_edges;
  std::vector<drivers::QuantizationReport> reports;
  std::vector<EstimateAtEdge> estimates;
  std::optional<ClockModel<domain::Host, domain::Rig>> final_model;
  std::size_t exchanges = 0;
  std::size_t exchanges_rejected = 0;
  std::string rig_serial;
  std::string rig_firmware;
  nlohmann::json rig_link = nlohmann::json::object();  ///< the rig link's timing settings
  drivers::EdgeLosses rig_lost;                        ///< edges the rig's capture lost (log overflow, link)
  bool has_rig = false;
  bool reports_quantization = false;
};

struct SourceAnalysis {
  std::string name;
  std::string clock;
  PulseTrainResult raw;
  std::optional<PulseTrainResult> corrected;
  drivers::EdgeLosses lost;
  std::uint64_t pulses_lost = 0;  ///< gaps in the train that the observer lost (not the source's misses)
  [[nodiscard]] const PulseTrainResult& best() const { return corrected ? *corrected : raw; }
};

/// Fills `a` as the edges come; a device lost mid-run leaves what came before (and throws on).
void acquire(Session& session, const PpsOptions& options, Acquired& a);
/// Each observer's pulse train (quantization-corrected where the receiver reports its error) and,
/// with a rig, the sync truth check. Throws BadInput when there are too few pulses to analyse.
std::vector<SourceAnalysis> analyse_sources(const Acquired& a, const PpsOptions& options,
                                            const HostStampLatency& host_latency,
                                            std::optional<TruthCheckResult>& truth);
/// The host observer's stamping latency as the bench declares it (`pps.host_latency_us`, one sigma
/// `pps.host_latency_sigma_us`).
HostStampLatency declared_host_latency(const config::DeviceConfig& pps);
/// Measurements, results, calibration and plots of the analysed sources.
void write_record(record::Record& rec, const Acquired& a, const std::vector<SourceAnalysis>& sources,
                  const std::optional<TruthCheckResult>& truth, const PpsOptions& options);

}  // namespace timerig::procedures::pps
