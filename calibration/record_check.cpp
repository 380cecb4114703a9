#include "calibration/record_check.hpp"

#include <cmath>
#include <regex>
#include <set>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::calibration {

namespace {

using nlohmann::json;

class Checker {
 public:
  explicit Checker(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const json* found, const std::string& expected) const {
    const std::string got = found == nullptr ? "nothing" : found->dump();
    throw BadInput(fmt::format("{}: {}: got {}, expected {}", source_, path, got.substr(0, 80), expected));
  }

  const json& member(const json& object, const std::string& path, const std::string& name) const {
    if (!object.is_object() || !object.contains(name)) {
      fail(join(path, name), nullptr, "a value (required)");
    }
    return object.at(name);
  }

  std::string string(const json& object, const std::string& path, const std::string& name, bool non_empty) const {
    const json& v = member(object, path, name);
    if (!v.is_string() || (non_empty && v.get<std::string>().empty())) {
      fail(join(path, name), &v, non_empty ? "a non-empty string" : "a string");
    }
    return v.get<std::string>();
  }

  std::string optional_string(const json& object, const std::string& path, const std::string& name) const {
    if (!object.contains(name)) {
      return {};
    }
    return string(object, path, name, false);
  }

  bool boolean(const json& object, const std::string& path, const std::string& name) const {
    const json& v = member(object, path, name);
    if (!v.is_boolean()) {
      fail(join(path, name), &v, "true or false");
    }
    return v.get<bool>();
  }

  double number(const json& object, const std::string& path, const std::string& name) const {
    const json& v = member(object, path, name);
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      fail(join(path, name), &v, "a finite number");
    }
    return v.get<double>();
  }

  std::optional<double> optional_number(const json& object, const std::string& path, const std::string& name) const {
    if (!object.contains(name)) {
      return std::nullopt;
    }
    return number(object, path, name);
  }

  std::string one_of(const json& object, const std::string& path, const std::string& name,
                     const std::set<std::string>& allowed) const {
    const json& v = member(object, path, name);
    if (!v.is_string() || allowed.count(v.get<std::string>()) == 0) {
      fail(join(path, name), &v, fmt::format("one of {}", fmt::join(allowed, ", ")));
    }
    return v.get<std::string>();
  }

  static std::string join(const std::string& path, const std::string& name) {
    return path.empty() ? name : path + "/" + name;
  }

 private:
  std::string source_;
};

CalibrationValue check_value(const Checker& c, const json& v, const std::string& path) {
  if (!v.is_object()) {
    c.fail(path, &v, "an object (a calibration value)");
  }
  CalibrationValue out;
  out.kind = c.one_of(v, path, "kind", {"sensor_model", "actuator_unit", "rig_unit"});
  out.key = c.string(v, path, "key", true);
  out.quantity = c.string(v, path, "quantity", true);
  out.value = c.number(v, path, "value");
  out.unit = c.string(v, path, "unit", false);
  out.model = c.optional_string(v, path, "model");
  out.airframe = c.optional_string(v, path, "airframe");
  out.position = c.optional_string(v, path, "position");
  if (v.contains("esc_node_id")) {
    const json& id = v.at("esc_node_id");
    if (!id.is_number_integer()) {
      c.fail(Checker::join(path, "esc_node_id"), &id, "an integer");
    }
    out.esc_node_id = id.get<std::int64_t>();
  }
  out.uncertainty = c.optional_number(v, path, "uncertainty");
  if (out.uncertainty && *out.uncertainty < 0) {
    c.fail(Checker::join(path, "uncertainty"), &v.at("uncertainty"), "a number >= 0 (one sigma)");
  }
  out.ci95_low = c.optional_number(v, path, "ci95_low");
  out.ci95_high = c.optional_number(v, path, "ci95_high");
  if (out.ci95_low && out.ci95_high && *out.ci95_low > *out.ci95_high) {
    c.fail(Checker::join(path, "ci95_low"), &v.at("ci95_low"), "ci95_low <= ci95_high");
  }
  if (out.kind == "actuator_unit" && out.airframe.empty()) {
    c.fail(Checker::join(path, "airframe"), nullptr, "the airframe an actuator unit was commissioned on");
  }
  return out;
}

}  // namespace

CheckedRecord check_record(const nlohmann::json& record, const std::string& source) {
  const Checker c(source);
  if (!record.is_object()) {
    c.fail("(root)", &record, "a record object");
  }
  const json& version = c.member(record, "", "schema_version");
  if (!version.is_number_integer() || version.get<std::int64_t>() != 1) {
    c.fail("schema_version", &version, "1 (the record schema this timerig reads)");
  }
  CheckedRecord out;
  auto& p = out.provenance;
  p.record_id = c.string(record, "", "record_id", true);
  static const std::regex uuid_v4("^[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}$");
  if (!std::regex_match(p.record_id, uuid_v4)) {
    c.fail("record_id", &record.at("record_id"), "a lower-case UUID v4");
  }
  const json& procedure = c.member(record, "", "procedure");
  p.procedure = c.string(procedure, "procedure", "name", true);
  p.procedure_version = c.string(procedure, "procedure", "version", true);
  const json& bench = c.member(record, "", "bench");
  p.bench = c.string(bench, "bench", "name", false);
  out.bench_file = c.string(bench, "bench", "file", false);
  const json& subject = c.member(record, "", "subject");
  out.subject_kind = c.string(subject, "subject", "kind", false);
  out.subject_model = c.string(subject, "subject", "model", false);
  out.subject_unit = c.string(subject, "subject", "unit", false);
  const json& rig = c.member(record, "", "rig");
  p.rig_serial = c.string(rig, "rig", "serial", false);
  p.rig_firmware = c.string(rig, "rig", "firmware_version", false);
  if (!c.member(record, "", "backends").is_object()) {
    c.fail("backends", &record.at("backends"), "an object of device kind -> backend");
  }
  p.conditions = c.one_of(record, "", "conditions", {"cold", "loaded", "endurance", "live"});
  p.software_version = c.string(record, "", "software_version", true);
  p.simulated = c.boolean(record, "", "simulated");
  const json& seed = c.member(record, "", "seed");
  if (!seed.is_null() && !(seed.is_number_unsigned() || (seed.is_number_integer() && seed.get<std::int64_t>() >= 0))) {
    c.fail("seed", &seed, "a non-negative integer or null");
  }
  p.started_utc = c.string(record, "", "started_utc", false);
  p.ended_utc = c.string(record, "", "ended_utc", false);
  p.outcome = c.one_of(record, "", "outcome", {"pass", "fail", "error", "aborted", "characterized"});
  out.partial = c.boolean(record, "", "partial");
  for (const char* list : {"notes", "phases", "measurements"}) {
    if (!c.member(record, "", list).is_array()) {
      c.fail(list, &record.at(list), "an array");
    }
  }
  if (!c.member(record, "", "raw").is_object()) {
    c.fail("raw", &record.at("raw"), "an object");
  }
  const json& results = c.member(record, "", "results");
  if (!results.is_object()) {
    c.fail("results", &results, "an object");
  }
  if (results.contains("calibration")) {
    const json& values = results.at("calibration");
    if (!values.is_array()) {
      c.fail("results/calibration", &values, "an array of calibration values");
    }
    std::set<std::pair<std::string, std::string>> seen;
    for (std::size_t i = 0; i < values.size(); ++i) {
      const std::string path = fmt::format("results/calibration/{}", i);
      out.values.push_back(check_value(c, values[i], path));
      const auto& v = out.values.back();
      if (!seen.insert({v.key, v.quantity}).second) {
        c.fail(path, &values[i], fmt::format("one value of '{}' for '{}' per record", v.quantity, v.key));
      }
    }
  }
  return out;
}

}  // namespace timerig::calibration
