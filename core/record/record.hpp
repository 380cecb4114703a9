#pragma once
// A procedure's result: what was measured, with units, limits, outcome and uncertainty, plus the
// provenance needed to trust it later. Reports and the calibration DB read records,
// never devices. The JSON form is specified by fixtures/schema/record.schema.json.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/record/calibration_value.hpp"
#include "core/record/plot.hpp"

namespace timerig::record {

enum class Outcome { pass, fail, marginal, unchecked };
/// pass: every measurement with limits is inside them; characterized: measured, but nothing had
/// limits to be judged against (a pass would claim a check that never ran).
enum class RecordOutcome { pass, fail, error, aborted, characterized };

std::string to_string(Outcome o);
std::string to_string(RecordOutcome o);

/// Acceptance limits of a measurement; either bound may be absent. A value inside the limits but
/// within `marginal_fraction` of the span from a bound is marked marginal (OpenHTF's marginal).
struct Limits {
  std::optional<double> low;
  std::optional<double> high;
  double marginal_fraction = 0.0;

  [[nodiscard]] Outcome judge(double value) const;
  [[nodiscard]] bool empty() const { return !low && !high; }
};

struct Measurement {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::optional<double> uncertainty;  ///< one sigma unless `uncertainty_kind` says otherwise
  std::string uncertainty_kind = "1sigma";
  Limits limits;
  Outcome outcome = Outcome::unchecked;
  std::string description;
};

struct Subject {
  std::string kind;  ///< "camera_model", "airframe", "rig", "pps_source", "budget", ...
  std::string model;
  std::string unit;
};

struct PhaseResult {
  std::string name;
  std::string status;  ///< "ok", "error", "aborted", "skipped"
  double started_s = 0.0;
  double ended_s = 0.0;
  std::string message;
};

/// Provenance filled in by whoever runs a procedure (the CLI), before the procedure starts.
struct Provenance {
  std::string bench_name;
  std::string bench_file;
  std::string conditions = "cold";  ///< cold | loaded | endurance | live
  std::string software_version;
  std::string rig_serial;
  std::string rig_firmware;
  /// The rig link's settings that shape its timing (a serial bridge's latency timer); empty when
  /// the link has none.
  nlohmann::json rig_link = nlohmann::json::object();
  std::map<std::string, std::string> backends;  ///< device kind -> driver name
  /// Device kind -> what it delivers as configured, read back from the device (the camera's
  /// pixel format, size, stride, rate, exposure).
  std::map<std::string, nlohmann::json> device_settings;
  std::optional<std::uint64_t> seed;
  bool simulated = false;
};

class Record {
 public:
  Record(std::string procedure, std::string procedure_version, Provenance provenance);

  [[nodiscard]] const std::string& id() const { return id_; }
  [[nodiscard]] const std::string& procedure() const { return procedure_; }
  Provenance& provenance() { return provenance_; }
  [[nodiscard]] const Provenance& provenance() const { return provenance_; }
  Subject& subject() { return subject_; }

  /// Adds a measurement, judging it against its limits; returns its outcome.
  Outcome measure(Measurement m);
  void note(std::string text) { notes_.push_back(std::move(text)); }
  /// Marks the record as holding only part of what the procedure meant to measure.
  void mark_partial(const std::string& why);
  /// The run was asked to stop before it was done: partial, aborted, with the reason "interrupted"
  /// (once, however often it is said).
  void mark_interrupted();
  [[nodiscard]] bool interrupted() const;
  void set_times(std::string started_utc, std::string ended_utc);
  void set_error(const std::string& message);
  void set_aborted(const std::string& message);

  /// Adds a plot view to `raw.plots`.
  void add_plot(const Plot& plot);
  /// Adds a value for the calibration DB to `results.calibration`.
  void calibrate(const CalibrationValue& value);

  /// Procedure-specific results (documented per procedure in the schema) and raw data.
  nlohmann::json& results() { return results_; }
  nlohmann::json& raw() { return raw_; }
  [[nodiscard]] const nlohmann::json& results() const { return results_; }

  /// Runs `body` as a named phase: times it (on the given clock reading function), records its
  /// status, and turns a device lost mid-phase into a partial, aborted record instead of a crash.
  /// Returns false when the phase did not complete (later phases should not run).
  bool phase(const std::string& name, const std::function<double()>& clock_s, const std::function<void()>& body);

  [[nodiscard]] RecordOutcome outcome() const;
  [[nodiscard]] bool partial() const { return !partial_reasons_.empty(); }
  /// Why the record is partial, one line per mark_partial() (also among its notes).
  [[nodiscard]] const std::vector<std::string>& partial_reasons() const { return partial_reasons_; }
  [[nodiscard]] const std::vector<Measurement>& measurements() const { return measurements_; }
  [[nodiscard]] const std::vector<PhaseResult>& phases() const { return phases_; }
  [[nodiscard]] nlohmann::json to_json() const;
  /// Writes `<dir>/<procedure>-<id8>.json` (or `path` when it ends in .json); returns the path.
  std::string write(const std::string& dir_or_path) const;

 private:
  std::string id_;
  std::string procedure_;
  std::string procedure_version_;
  Provenance provenance_;
  Subject subject_;
  std::vector<Measurement> measurements_;
  std::vector<PhaseResult> phases_;
  std::vector<std::string> notes_;
  std::string started_utc_;
  std::string ended_utc_;
  std::string error_;
  bool aborted_ = false;
  std::vector<std::string> partial_reasons_;
  nlohmann::json results_ = nlohmann::json::object();
  nlohmann::json raw_ = {{"plots", nlohmann::json::array()}};
};

/// A fresh random record id (UUID v4 text). Records of two runs never share an id, even under
/// one seed: the id names the run, not its content.
std::string new_record_id();

/// The JSON value of a result with its uncertainty: {"value": v, "uncertainty_us": u}.
nlohmann::json with_uncertainty(double value, double uncertainty, const std::string& key = "uncertainty_us");

}  // namespace timerig::record
