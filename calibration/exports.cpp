#include "calibration/exports.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <set>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

namespace timerig::calibration {

namespace {

/// PX4's quad-x rotor order and spin directions (its iris and x500 SITL models number rotor_N this
/// way), so that a unit commissioned at a position drives the same rotor in the simulator.
struct Rotor {
  std::string_view position;
  int number;
  std::string_view direction;
};
constexpr std::array<Rotor, 4> kQuadX = {{
    {"front_right", 0, "ccw"},
    {"rear_left", 1, "ccw"},
    {"front_left", 2, "cw"},
    {"rear_right", 3, "cw"},
}};

/// The motor elements timerig does not measure, as PX4's SITL models set them.
struct MotorDefaults {
  const char* source;
  const char* max_rot_velocity;
  const char* motor_constant;
  const char* moment_constant;
  const char* command_topic;
  const char* rotor_drag;
  const char* rolling_moment;
  const char* slowdown;
};
constexpr MotorDefaults kIris = {"PX4 gazebo-classic iris",     "1100",     "5.84e-06", "0.06",
                                 "/gazebo/command/motor_speed", "0.000175", "1e-06",    "10"};
constexpr MotorDefaults kX500 = {"PX4 gz x500",         "1000.0",      "8.54858e-06", "0.016",
                                 "command/motor_speed", "8.06428e-05", "1e-06",       "10"};

struct RotorConstants {
  const StoredValue* up = nullptr;
  const StoredValue* down = nullptr;
  std::string position;
};

bool starts_with(const std::string& s, std::string_view prefix) { return s.rfind(prefix, 0) == 0; }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) {
    return s;
  }
  std::string out = "\"";
  for (const char c : s) {
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return out + "\"";
}

std::string number(const std::optional<double>& v) { return v ? fmt::format("{}", *v) : std::string(); }

}  // namespace

double to_seconds(double value, const std::string& unit, const std::string& what) {
  // Divide by the exact per-second count: 8200 us / 1e6 is 0.0082, where 8200 * 1e-6 is not.
  static const std::map<std::string, double> per_second = {{"s", 1.0}, {"ms", 1e3}, {"us", 1e6}, {"ns", 1e9}};
  const auto it = per_second.find(unit);
  if (it == per_second.end()) {
    throw BadInput(fmt::format("{}: unit \"{}\" is not a time unit (s, ms, us, ns)", what, unit));
  }
  return value / it->second;
}

std::map<int, RotorUnit> airframe_rotor_units(const std::vector<StoredValue>& values, const std::string& airframe) {
  // A unit belongs to the airframe of its latest commissioning; values arrive oldest first.
  std::map<std::string, std::string> unit_airframe;
  std::set<std::string> airframes;
  for (const auto& s : values) {
    if (s.value.kind == "actuator_unit") {
      unit_airframe[s.value.key] = s.value.airframe;
      airframes.insert(s.value.airframe);
    }
  }
  if (airframes.count(airframe) == 0) {
    throw BadInput(
        fmt::format("export: unknown airframe '{}' (known: {})", airframe,
                    airframes.empty() ? std::string("none") : fmt::format("{}", fmt::join(airframes, ", "))));
  }
  std::map<std::string, RotorConstants> rotors;  // unit serial -> its latest time constants
  for (const auto& s : values) {
    const auto& v = s.value;
    if (v.kind != "actuator_unit" || v.airframe != airframe || unit_airframe[v.key] != airframe) {
      continue;
    }
    auto& r = rotors[v.key];
    r.position = v.position;
    if (starts_with(v.quantity, "tau_up")) {
      r.up = &s;
    } else if (starts_with(v.quantity, "tau_down")) {
      r.down = &s;
    }
  }
  std::map<int, RotorUnit> out;
  for (const auto& [serial, r] : rotors) {
    if (r.up == nullptr || r.down == nullptr) {
      throw BadInput(fmt::format("export: unit '{}' of airframe '{}' has no {} calibration", serial, airframe,
                                 r.up == nullptr ? "tau_up" : "tau_down"));
    }
    const auto rotor =
        std::find_if(kQuadX.begin(), kQuadX.end(), [&](const Rotor& q) { return q.position == r.position; });
    if (rotor == kQuadX.end()) {
      throw BadInput(
          fmt::format("export: unit '{}' sits at position '{}', which has no PX4 quad-x rotor (front_right, rear_left, "
                      "front_left, rear_right)",
                      serial, r.position));
    }
    if (out.count(rotor->number) != 0) {
      throw BadInput(fmt::format("export: two units of airframe '{}' sit at position '{}'", airframe, r.position));
    }
    out[rotor->number] = {rotor->number,
                          serial,
                          r.position,
                          std::string(rotor->direction),
                          to_seconds(r.up->value.value, r.up->value.unit, serial + " " + r.up->value.quantity),
                          to_seconds(r.down->value.value, r.down->value.unit, serial + " " + r.down->value.quantity),
                          r.up->provenance.record_id,
                          r.down->provenance.record_id};
  }
  return out;
}

std::string export_sdf(const std::vector<StoredValue>& values, const std::string& airframe, SdfFlavor flavor) {
  const auto rotors = airframe_rotor_units(values, airframe);
  const MotorDefaults& d = flavor == SdfFlavor::gazebo_classic ? kIris : kX500;
  std::map<int, std::string> blocks;  // by motor number
  for (const auto& [n, r] : rotors) {
    std::string block =
        fmt::format("    <!-- rotor {} ({}): unit {}, tau_up from record {}, tau_down from record {} -->\n", n,
                    r.position, r.serial, r.up_record_id, r.down_record_id);
    if (flavor == SdfFlavor::gazebo_classic) {
      block += fmt::format("    <plugin name='{}_motor_model' filename='libgazebo_motor_model.so'>\n", r.position);
      block += "      <robotNamespace></robotNamespace>\n";
    } else {
      block +=
          "    <plugin filename=\"gz-sim-multicopter-motor-model-system\" "
          "name=\"gz::sim::systems::MulticopterMotorModel\">\n";
    }
    block += fmt::format("      <jointName>rotor_{}_joint</jointName>\n", n);
    block += fmt::format("      <linkName>rotor_{}</linkName>\n", n);
    block += fmt::format("      <turningDirection>{}</turningDirection>\n", r.direction);
    block += fmt::format("      <timeConstantUp>{}</timeConstantUp>\n", r.tau_up_s);
    block += fmt::format("      <timeConstantDown>{}</timeConstantDown>\n", r.tau_down_s);
    block += fmt::format("      <maxRotVelocity>{}</maxRotVelocity>\n", d.max_rot_velocity);
    block += fmt::format("      <motorConstant>{}</motorConstant>\n", d.motor_constant);
    block += fmt::format("      <momentConstant>{}</momentConstant>\n", d.moment_constant);
    block += fmt::format("      <commandSubTopic>{}</commandSubTopic>\n", d.command_topic);
    block += fmt::format("      <motorNumber>{}</motorNumber>\n", n);
    block += fmt::format("      <rotorDragCoefficient>{}</rotorDragCoefficient>\n", d.rotor_drag);
    block += fmt::format("      <rollingMomentCoefficient>{}</rollingMomentCoefficient>\n", d.rolling_moment);
    if (flavor == SdfFlavor::gazebo_classic) {
      block += fmt::format("      <motorSpeedPubTopic>/motor_speed/{}</motorSpeedPubTopic>\n", n);
    }
    block += fmt::format("      <rotorVelocitySlowdownSim>{}</rotorVelocitySlowdownSim>\n", d.slowdown);
    if (flavor == SdfFlavor::gz_sim) {
      block += "      <motorType>velocity</motorType>\n";
    }
    block += "    </plugin>\n";
    blocks[n] = std::move(block);
  }
  std::string out = fmt::format(
      "<!-- Motor models of airframe {} from the timerig calibration store: timeConstantUp/Down are the\n"
      "     commissioned first-order time constants of each unit, in seconds; every other element keeps the\n"
      "     {} value. Replace the model's motor plugins with these (or let the export patch a model file in place). "
      "-->\n",
      airframe, d.source);
  for (const auto& [n, block] : blocks) {
    out += block;
  }
  return out;
}

std::string export_kalibr(const std::vector<StoredValue>& values) {
  // Latest value of each quantity per sensor model, models in order of first appearance.
  std::vector<std::string> models;
  std::map<std::string, std::map<std::string, const StoredValue*>> latest;
  for (const auto& s : values) {
    if (s.value.kind != "sensor_model") {
      continue;
    }
    if (latest.count(s.value.key) == 0) {
      models.push_back(s.value.key);
    }
    latest[s.value.key][s.value.quantity] = &s;
  }
  if (models.empty()) {
    throw BadInput("export: the store holds no sensor model results for a Kalibr-style file");
  }
  YAML::Emitter out;
  out << YAML::Comment(
             "Kalibr-style camera timing from the timerig calibration store, one block per sensor model.\n"
             "timeshift_cam_imu [s]: t_imu = t_cam + timeshift_cam_imu, i.e. the offset from a driver stamp to the\n"
             "true exposure time on the canonical clock. timerig: every measured timing quantity of the model.")
      << YAML::Newline;
  out << YAML::BeginMap;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const auto& quantities = latest[models[i]];
    out << YAML::Key << fmt::format("cam{}", i) << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "camera_model_name" << YAML::Value << models[i];
    const StoredValue* shift = nullptr;
    for (const auto& [q, s] : quantities) {
      if (starts_with(q, "timeshift_cam_imu") || (shift == nullptr && starts_with(q, "stamp_to_measure"))) {
        shift = s;
      }
    }
    if (shift != nullptr) {
      out << YAML::Key << "timeshift_cam_imu" << YAML::Value
          << to_seconds(shift->value.value, shift->value.unit, models[i] + " " + shift->value.quantity)
          << YAML::Comment(fmt::format("{} of record {}", shift->value.quantity, shift->provenance.record_id));
    }
    out << YAML::Key << "timerig" << YAML::Value << YAML::BeginMap;
    for (const auto& [q, s] : quantities) {
      out << YAML::Key << q << YAML::Value << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "value" << YAML::Value << s->value.value;
      out << YAML::Key << "unit" << YAML::Value << s->value.unit;
      if (s->value.uncertainty) {
        out << YAML::Key << "uncertainty" << YAML::Value << *s->value.uncertainty;
      }
      out << YAML::Key << "record_id" << YAML::Value << s->provenance.record_id;
      out << YAML::EndMap;
    }
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string export_csv(const std::vector<StoredValue>& values) {
  std::string out =
      "kind,key,model,airframe,position,esc_node_id,quantity,value,unit,uncertainty,ci95_low,ci95_high,record_id,"
      "procedure,procedure_version,bench,rig_serial,rig_firmware,software_version,conditions,outcome,simulated,"
      "started_utc,ended_utc,imported_utc\n";
  for (const auto& s : values) {
    const auto& v = s.value;
    const auto& p = s.provenance;
    const std::vector<std::string> fields = {v.kind,
                                             v.key,
                                             v.model,
                                             v.airframe,
                                             v.position,
                                             v.esc_node_id ? std::to_string(*v.esc_node_id) : std::string(),
                                             v.quantity,
                                             fmt::format("{}", v.value),
                                             v.unit,
                                             number(v.uncertainty),
                                             number(v.ci95_low),
                                             number(v.ci95_high),
                                             p.record_id,
                                             p.procedure,
                                             p.procedure_version,
                                             p.bench,
                                             p.rig_serial,
                                             p.rig_firmware,
                                             p.software_version,
                                             p.conditions,
                                             p.outcome,
                                             p.simulated ? "true" : "false",
                                             p.started_utc,
                                             p.ended_utc,
                                             p.imported_utc};
    for (std::size_t i = 0; i < fields.size(); ++i) {
      out += (i == 0 ? "" : ",") + csv_field(fields[i]);
    }
    out += "\n";
  }
  return out;
}

nlohmann::json export_json(const std::vector<StoredValue>& values, const std::vector<nlohmann::json>& records,
                           int schema_version) {
  nlohmann::json j;
  j["store_schema_version"] = schema_version;
  j["values"] = nlohmann::json::array();
  for (const auto& s : values) {
    j["values"].push_back(to_json(s));
  }
  j["records"] = records;
  return j;
}

}  // namespace timerig::calibration
