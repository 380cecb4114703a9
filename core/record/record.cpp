#include "core/record/record.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::record {

std::string to_string(Outcome o) {
  switch (o) {
    case Outcome::pass:
      return "pass";
    case Outcome::fail:
      return "fail";
    case Outcome::marginal:
      return "marginal";
    case Outcome::unchecked:
      return "unchecked";
  }
  return "unchecked";
}

std::string to_string(RecordOutcome o) {
  switch (o) {
    case RecordOutcome::pass:
      return "pass";
    case RecordOutcome::fail:
      return "fail";
    case RecordOutcome::error:
      return "error";
    case RecordOutcome::aborted:
      return "aborted";
    case RecordOutcome::characterized:
      return "characterized";
  }
  return "error";
}

Outcome Limits::judge(double value) const {
  if (empty()) {
    return Outcome::unchecked;
  }
  if (std::isnan(value) || (low && value < *low) || (high && value > *high)) {
    return Outcome::fail;
  }
  if (marginal_fraction > 0 && low && high) {
    const double margin = (*high - *low) * marginal_fraction;
    if (value < *low + margin || value > *high - margin) {
      return Outcome::marginal;
    }
  }
  return Outcome::pass;
}

std::string new_record_id() {
  std::random_device rd;
  std::uniform_int_distribution<unsigned> byte(0, 255);
  std::array<unsigned, 16> b{};
  for (auto& v : b) {
    v = byte(rd);
  }
  b[6] = (b[6] & 0x0fU) | 0x40U;  // version 4
  b[8] = (b[8] & 0x3fU) | 0x80U;  // RFC 4122 variant
  return fmt::format(
      "{:02x}{:02x}{:02x}{:02x}-{:02x}{:02x}-{:02x}{:02x}-{:02x}{:02x}-{:02x}{:02x}{:02x}{:02x}{:02x}{:02x}", b[0],
      b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14], b[15]);
}

nlohmann::json with_uncertainty(double value, double uncertainty, const std::string& key) {
  return nlohmann::json{{"value", value}, {key, uncertainty}};
}

Record::Record(std::string procedure, std::string procedure_version, Provenance provenance)
    : id_(new_record_id()),
      procedure_(std::move(procedure)),
      procedure_version_(std::move(procedure_version)),
      provenance_(std::move(provenance)) {}

Outcome Record::measure(Measurement m) {
  m.outcome = m.limits.judge(m.value);
  const Outcome o = m.outcome;
  measurements_.push_back(std::move(m));
  return o;
}

void Record::mark_partial(const std::string& why) {
  partial_reasons_.push_back(why);
  notes_.push_back("partial: " + why);
}

void Record::add_plot(const Plot& plot) {
  if (!raw_["plots"].is_array()) {
    raw_["plots"] = nlohmann::json::array();
  }
  raw_["plots"].push_back(plot.to_json());
}

void Record::calibrate(const CalibrationValue& value) {
  if (!results_["calibration"].is_array()) {
    results_["calibration"] = nlohmann::json::array();
  }
  results_["calibration"].push_back(value.to_json());
}

void Record::mark_interrupted() {
  if (!interrupted()) {
    mark_partial("interrupted");
  }
  aborted_ = true;
}

bool Record::interrupted() const {
  return std::find(partial_reasons_.begin(), partial_reasons_.end(), "interrupted") != partial_reasons_.end();
}

void Record::set_times(std::string started_utc, std::string ended_utc) {
  started_utc_ = std::move(started_utc);
  ended_utc_ = std::move(ended_utc);
}

void Record::set_error(const std::string& message) { error_ = message; }

void Record::set_aborted(const std::string& message) {
  aborted_ = true;
  notes_.push_back("aborted: " + message);
}

bool Record::phase(const std::string& name, const std::function<double()>& clock_s, const std::function<void()>& body) {
  PhaseResult result{name, "ok", clock_s(), 0.0, ""};
  bool completed = true;
  try {
    body();
  } catch (const Interrupted& e) {
    result.status = "aborted";
    result.message = e.what();
    mark_interrupted();
    completed = false;
  } catch (const DeviceError& e) {
    result.status = e.lost() ? "aborted" : "error";
    result.message = e.what();
    if (e.lost()) {
      mark_partial(fmt::format("device lost during phase '{}': {}", name, e.what()));
      aborted_ = true;
    } else {
      error_ = e.what();
    }
    completed = false;
  }
  result.ended_s = clock_s();
  phases_.push_back(std::move(result));
  return completed;
}

RecordOutcome Record::outcome() const {
  if (!error_.empty()) {
    return RecordOutcome::error;
  }
  if (aborted_) {
    return RecordOutcome::aborted;
  }
  bool checked = false;
  for (const auto& m : measurements_) {
    if (m.outcome == Outcome::fail) {
      return RecordOutcome::fail;
    }
    checked = checked || m.outcome != Outcome::unchecked;
  }
  return checked || measurements_.empty() ? RecordOutcome::pass : RecordOutcome::characterized;
}

nlohmann::json Record::to_json() const {
  nlohmann::json j;
  j["schema_version"] = 1;
  j["record_id"] = id_;
  j["procedure"] = {{"name", procedure_}, {"version", procedure_version_}};
  j["bench"] = {{"name", provenance_.bench_name}, {"file", provenance_.bench_file}};
  j["subject"] = {{"kind", subject_.kind}, {"model", subject_.model}, {"unit", subject_.unit}};
  j["rig"] = {{"serial", provenance_.rig_serial}, {"firmware_version", provenance_.rig_firmware}};
  if (!provenance_.rig_link.empty()) {
    j["rig"]["link"] = provenance_.rig_link;
  }
  j["backends"] = provenance_.backends;
  if (!provenance_.device_settings.empty()) {
    j["device_settings"] = provenance_.device_settings;
  }
  j["conditions"] = provenance_.conditions;
  j["software_version"] = provenance_.software_version;
  j["simulated"] = provenance_.simulated;
  j["seed"] = provenance_.seed ? nlohmann::json(*provenance_.seed) : nlohmann::json(nullptr);
  j["started_utc"] = started_utc_;
  j["ended_utc"] = ended_utc_;
  j["outcome"] = to_string(outcome());
  j["partial"] = partial();
  if (!error_.empty()) {
    j["error"] = error_;
  }
  j["notes"] = notes_;
  auto phases = nlohmann::json::array();
  for (const auto& p : phases_) {
    nlohmann::json pj = {{"name", p.name}, {"status", p.status}, {"started_s", p.started_s}, {"ended_s", p.ended_s}};
    if (!p.message.empty()) {
      pj["message"] = p.message;
    }
    phases.push_back(std::move(pj));
  }
  j["phases"] = phases;
  auto ms = nlohmann::json::array();
  for (const auto& m : measurements_) {
    nlohmann::json mj = {{"name", m.name}, {"value", m.value}, {"unit", m.unit}, {"outcome", to_string(m.outcome)}};
    if (m.uncertainty) {
      mj["uncertainty"] = *m.uncertainty;
      mj["uncertainty_kind"] = m.uncertainty_kind;
    }
    nlohmann::json limits = nlohmann::json::object();
    if (m.limits.low) {
      limits["low"] = *m.limits.low;
    }
    if (m.limits.high) {
      limits["high"] = *m.limits.high;
    }
    mj["limits"] = limits;
    if (!m.description.empty()) {
      mj["description"] = m.description;
    }
    ms.push_back(std::move(mj));
  }
  j["measurements"] = ms;
  j["results"] = results_;
  j["raw"] = raw_;
  return j;
}

std::string Record::write(const std::string& dir_or_path) const {
  namespace fs = std::filesystem;
  fs::path path(dir_or_path);
  if (path.extension() != ".json") {
    fs::create_directories(path);
    path /= fmt::format("{}-{}.json", procedure_, id_.substr(0, 8));
  } else if (path.has_parent_path()) {
    fs::create_directories(path.parent_path());
  }
  // Write to a temporary file and rename, so a crash never leaves half a record behind.
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) {
      throw DeviceError(fmt::format("cannot write record to {}", tmp.string()));
    }
    out << to_json().dump(2) << '\n';
  }
  fs::rename(tmp, path);
  return path.string();
}

}  // namespace timerig::record
