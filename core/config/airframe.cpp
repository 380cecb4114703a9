#include "core/config/airframe.hpp"

#include <set>

namespace timerig::config {

namespace {
/// A motor's declared ESC telemetry delay (sample -> message on the bus), if it has one.
std::optional<TelemetryDelay> parse_telemetry_delay(const ConfigNode& m) {
  if (!m.has("telemetry_delay_ms")) {
    if (m.has("telemetry_delay_sigma_ms")) {
      m.fail("telemetry_delay_sigma_ms", "telemetry_delay_ms beside it (a sigma of which delay?)");
    }
    return std::nullopt;
  }
  TelemetryDelay d;
  d.ms = m.number("telemetry_delay_ms", Range::between(0, 1000));
  d.sigma_ms = m.number_or("telemetry_delay_sigma_ms", 0.5 * d.ms, Range::between(0, 1000));
  return d;
}
}  // namespace

Airframe Airframe::load(const std::string& path) { return parse(ConfigNode::load_file(path)); }

Airframe Airframe::parse(const ConfigNode& root) {
  root.expect_map("an airframe: a map with `airframe:` and `motors:`");
  root.expect_keys({"airframe", "model", "description", "limits", "motors", "steps", "tacho"});
  Airframe af(root);
  af.file_ = root.file();
  af.name_ = root.string("airframe");
  af.model_ = root.string_or("model", "");
  if (const auto limits = root.optional_child("limits")) {
    limits->expect_keys({"throttle_min", "throttle_max", "max_current_a", "telemetry_timeout_ms"});
    af.limits_.throttle_min = limits->number_or("throttle_min", af.limits_.throttle_min, Range::probability());
    af.limits_.throttle_max = limits->number_or("throttle_max", af.limits_.throttle_max, Range::probability());
    if (af.limits_.throttle_max <= af.limits_.throttle_min) {
      limits->fail("throttle_max", "a value above throttle_min");
    }
    af.limits_.max_current_a = limits->number_or("max_current_a", af.limits_.max_current_a, Range::positive());
    af.limits_.telemetry_timeout_ms =
        limits->number_or("telemetry_timeout_ms", af.limits_.telemetry_timeout_ms, Range::positive());
  }
  if (const auto tacho = root.optional_child("tacho")) {
    tacho->expect_keys({"first_channel"});
    af.tacho_first_channel_ = static_cast<int>(tacho->integer("first_channel", Range::between(0, 63)));
  }
  const ConfigNode motors = root.child("motors");
  const auto items = motors.items();
  if (items.empty()) {
    motors.fail_here("at least one motor");
  }
  std::set<std::string> serials;
  std::set<std::int64_t> node_ids;
  int index = 0;
  for (const auto& m : items) {
    m.expect_keys({"position", "esc_node_id", "esc_index", "serial", "mock", "blades", "esc_model",
                   "telemetry_delay_ms", "telemetry_delay_sigma_ms"});
    MotorConfig motor{.position = m.string("position"),
                      .esc_index = static_cast<int>(m.integer_or("esc_index", index, Range::between(0, 19))),
                      .esc_node_id = static_cast<int>(m.integer("esc_node_id", Range::between(1, 127))),
                      .serial = m.string("serial"),
                      .blades = static_cast<int>(m.integer_or("blades", 2, Range::between(1, 12))),
                      .esc_model = m.string_or("esc_model", ""),
                      .telemetry_delay = parse_telemetry_delay(m),
                      .mock = m.optional_child("mock"),
                      .node = m};
    if (!serials.insert(motor.serial).second) {
      m.fail("serial", "a serial not used by another motor of this airframe");
    }
    if (!node_ids.insert(motor.esc_node_id).second) {
      m.fail("esc_node_id", "a node id not used by another motor of this airframe");
    }
    af.motors_.push_back(std::move(motor));
    ++index;
  }
  return af;
}

}  // namespace timerig::config
