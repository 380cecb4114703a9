#pragma once
// What a procedure command calls to honour `--conditions`: on `loaded` it starts the bench's load
// generators (real stressors on real benches; mock traffic is handed to the mocks on simulated
// ones), on `endurance` it provides the windowed trend analysis, and at the end it writes both
// into the record.

#include <memory>
#include <optional>

#include "procedures/conditions/endurance.hpp"
#include "procedures/conditions/load_generators.hpp"
#include "session/session.hpp"

namespace timerig::conditions {

class ConditionsScope {
 public:
  /// Starts the load for `loaded`; reads the bench's `procedures.endurance` settings for
  /// `endurance` (windows start at the session's current time).
  explicit ConditionsScope(Session& session);
  ConditionsScope(const ConditionsScope&) = delete;
  ConditionsScope& operator=(const ConditionsScope&) = delete;

  [[nodiscard]] bool loaded() const { return loaded_; }
  [[nodiscard]] bool endurance() const { return windows_ != nullptr; }
  /// Extra mock traffic for simulated devices under `loaded` (none otherwise).
  [[nodiscard]] std::optional<MockTraffic> mock_traffic() const;
  /// Feed every latency here (no-op unless endurance).
  void observe(HostTime at, Duration latency);
  /// Stops the load and adds conditions, load and endurance verdict to the record.
  void finish(record::Record& rec, HostTime end);

 private:
  Session& session_;
  bool loaded_ = false;
  LoadSpec load_;
  std::unique_ptr<LoadGenerators> generators_;
  std::unique_ptr<EnduranceWindows> windows_;
};

}  // namespace timerig::conditions
