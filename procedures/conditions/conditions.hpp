#pragma once
// What a procedure calls to honour `--conditions` (real or refused):
//   loaded     the bench's `load:` generators run for the procedure's whole run: real stressors on a
//              bench with real devices (any procedure), competing mock traffic on a simulated one
//              (only a procedure whose simulated pipeline that traffic can load: pipeline-latency);
//   endurance  the run is split into windows whose p99 trend is tested (a procedure that feeds a
//              latency per message: pipeline-latency).
// A procedure that cannot honour the session's condition refuses it before anything runs (BadInput,
// exit 2) naming the procedures that can. The record carries the evidence: `results.load`
// (settings and what the generators achieved) and `results.endurance`.

#include <memory>
#include <optional>
#include <string>

#include "procedures/conditions/endurance.hpp"
#include "procedures/conditions/load_generators.hpp"
#include "session/session.hpp"

namespace timerig::procedures::conditions {

/// What a procedure can do with a condition besides running real load on a real bench.
struct Honours {
  bool simulated_load = false;  ///< its simulated pipeline takes the bench's mock traffic
  bool endurance = false;       ///< it feeds latencies to the endurance windows
};

class ConditionsScope {
 public:
  /// Refuses what `procedure` cannot honour; starts the load for `loaded`; reads the bench's
  /// `procedures.endurance` settings for `endurance` (windows start at the session's current time).
  ConditionsScope(Session& session, const std::string& procedure, Honours honours = {});
  ConditionsScope(const ConditionsScope&) = delete;
  ConditionsScope& operator=(const ConditionsScope&) = delete;

  [[nodiscard]] bool loaded() const { return loaded_; }
  [[nodiscard]] bool endurance() const { return windows_ != nullptr; }
  /// Extra mock traffic for simulated devices under `loaded` (none otherwise).
  [[nodiscard]] std::optional<MockTraffic> mock_traffic() const;
  /// Feed every latency here (no-op unless endurance).
  void observe(HostTime at, Duration latency);
  /// Stops the load and adds conditions, load and endurance verdict to the record. `mock_achieved`:
  /// what the mock traffic did (a simulated pipeline's count), for the evidence.
  void finish(record::Record& rec, HostTime end, const nlohmann::json& mock_achieved = nlohmann::json::object());

 private:
  Session& session_;
  bool loaded_ = false;
  LoadSpec load_;
  std::unique_ptr<LoadGenerators> generators_;
  std::unique_ptr<EnduranceWindows> windows_;
};

}  // namespace timerig::procedures::conditions
