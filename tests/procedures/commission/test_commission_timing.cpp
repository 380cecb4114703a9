// Commissioning's dead time against the mock motors' truth where it used to go wrong: slow motors
// stepped before they settled (tachometer), and ESC telemetry alone, whose delay cannot be told
// from the motor's dead time unless the airframe declares it or the calibration store holds it for
// the ESC model from an earlier commissioning with the tachometer.

#include <catch2/catch.hpp>

#include <cmath>

#include <fmt/format.h>

#include "calibration/store.hpp"
#include "procedures/commission/commission.hpp"
#include "tests/procedures/commission/commission_fixtures.hpp"

using namespace timerig;
using namespace timerig::test;

namespace {

struct Motor {
  double tau_up_ms;
  double tau_down_ms;
  double dead_time_ms;
  double telemetry_hz;
  int telemetry_hold;
};

/// The hexacopter of the telemetry cases: tau 17-200 ms, dead time 0-20 ms, telemetry 50-500 Hz
/// held 1-14 samples, every ESC 2 ms late.
const std::vector<Motor> kHexacopter = {{17, 25, 0.5, 50, 14}, {45, 80, 20, 90, 3},  {200, 150, 9, 500, 1},
                                        {90, 170, 14, 150, 7}, {30, 40, 4, 250, 10}, {120, 200, 17, 70, 2}};
constexpr double kTelemetryDelayMs = 2.0;

/// `motor_keys` go into each motor's entry beside its mock block (esc_model, declared delay).
config::Airframe airframe(const std::string& name, const std::vector<Motor>& motors, bool tacho, double hold_ms,
                          const std::string& motor_keys) {
  std::string yaml = fmt::format(
      "airframe: {}\nmodel: test-hex\nlimits: {{throttle_min: 0.05, throttle_max: 0.6, max_current_a: 40, "
      "telemetry_timeout_ms: 400}}\n{}steps: {{operating_points: [0.2, 0.35], step: 0.1, repeats: 2, hold_ms: {}, "
      "settle_ms: {}}}\nmotors:\n",
      name, tacho ? "tacho: {first_channel: 4}\n" : "", hold_ms, hold_ms + 500);
  for (std::size_t i = 0; i < motors.size(); ++i) {
    const auto& m = motors[i];
    yaml += fmt::format(
        "  - {{position: m{}, esc_node_id: {}, serial: {}-{}{}, mock: {{tau_up_ms: {}, tau_down_ms: {}, "
        "dead_time_ms: {}, rpm_max: 28000, telemetry_hz: {}, telemetry_hold: {}, telemetry_delay_ms: {}, "
        "noise_rpm: 30}}}}\n",
        i, 10 + i, name, i, motor_keys, m.tau_up_ms, m.tau_down_ms, m.dead_time_ms, m.telemetry_hz, m.telemetry_hold,
        kTelemetryDelayMs);
  }
  return config::Airframe::parse(config::ConfigNode::from_string(yaml, name + ".yaml"));
}

const nlohmann::json& motor(const nlohmann::json& record, std::size_t i) { return record["results"]["motors"][i]; }

bool covers(const nlohmann::json& e, double truth) {
  return e["ci95_low"].get<double>() <= truth && truth <= e["ci95_high"].get<double>();
}

}  // namespace

TEST_CASE("commission: slow motors stepped before they settled keep an unbiased dead time (tachometer)") {
  // Hold 1 s against tau_down up to 350 ms: each step starts while the motor still drifts back
  // from the one before, which read as a late onset (dead time +0.3 to +1.1 ms, z up to 14).
  const std::vector<Motor> slow = {
      {150, 350, 6, 200, 3}, {200, 300, 12, 200, 3}, {90, 250, 2, 200, 3}, {120, 200, 17, 200, 3}};
  const auto af = airframe("slow", slow, true, 1000, "");
  Session session(mock_can_session(21));
  const auto j = procedures::commission::run(session, af).to_json();
  REQUIRE(j["outcome"] == "characterized");  // commissioning has no limits to judge
  int covered = 0;
  for (std::size_t i = 0; i < slow.size(); ++i) {
    const auto& m = motor(j, i);
    INFO("motor " << i << ": " << m.dump());
    CHECK(m["rpm_source"] == "tachometer");
    CHECK(m["dead_time_reference"] == "command_to_motor");
    CHECK(covers(m["dead_time_ms"], slow[i].dead_time_ms));
    CHECK(std::abs(m["dead_time_ms"]["value"].get<double>() - slow[i].dead_time_ms) < 0.1);
    covered += covers(m["tau_up_ms"], slow[i].tau_up_ms) ? 1 : 0;
    covered += covers(m["tau_down_ms"], slow[i].tau_down_ms) ? 1 : 0;
    CHECK(std::abs(m["tau_up_ms"]["value"].get<double>() - slow[i].tau_up_ms) < 0.01 * slow[i].tau_up_ms);
    CHECK(std::abs(m["tau_down_ms"]["value"].get<double>() - slow[i].tau_down_ms) < 0.01 * slow[i].tau_down_ms);
  }
  CHECK(covered >= 7);  // eight 95 % intervals: one miss is within reason
}

TEST_CASE("commission: telemetry alone with the delay declared in the airframe gives the motor's dead time") {
  const auto af = airframe("hex-declared", kHexacopter, false, 1400,
                           fmt::format(", telemetry_delay_ms: {}, telemetry_delay_sigma_ms: 0.1", kTelemetryDelayMs));
  Session session(mock_can_session(22));
  const auto j = procedures::commission::run(session, af).to_json();
  REQUIRE(j["outcome"] == "characterized");  // commissioning has no limits to judge
  int covered = 0;
  for (std::size_t i = 0; i < kHexacopter.size(); ++i) {
    const auto& m = motor(j, i);
    INFO("motor " << i << ": " << m.dump());
    CHECK(m["rpm_source"] == "esc_telemetry");
    CHECK(m["dead_time_reference"] == "command_to_motor");
    CHECK(m["telemetry_delay"]["source"] == "airframe");
    CHECK(m["telemetry_delay"]["value_ms"].get<double>() == kTelemetryDelayMs);
    covered += covers(m["dead_time_ms"], kHexacopter[i].dead_time_ms) ? 1 : 0;
  }
  CHECK(covered >= 5);  // 95 % intervals: one miss in six is within reason, two is not
}

TEST_CASE("commission: telemetry alone with no delay known times command -> telemetry and says so") {
  const auto af = airframe("hex-unknown", kHexacopter, false, 1400, "");
  Session session(mock_can_session(23));
  const auto j = procedures::commission::run(session, af).to_json();
  REQUIRE(j["outcome"] == "characterized");  // commissioning has no limits to judge
  bool noted = false;
  for (const auto& n : j["notes"]) {
    noted = noted || n.get<std::string>().find("command -> telemetry") != std::string::npos;
  }
  CHECK(noted);
  int covered = 0;
  for (std::size_t i = 0; i < kHexacopter.size(); ++i) {
    const auto& m = motor(j, i);
    INFO("motor " << i << ": " << m.dump());
    CHECK(m["dead_time_reference"] == "command_to_telemetry");
    CHECK_FALSE(m.contains("telemetry_delay"));
    // What telemetry can see: the motor's dead time plus the ESC's delay.
    covered += covers(m["dead_time_ms"], kHexacopter[i].dead_time_ms + kTelemetryDelayMs) ? 1 : 0;
  }
  CHECK(covered >= 5);
}

TEST_CASE(
    "commission: the tachometer measures an ESC model's telemetry delay; telemetry-only runs take it from the store") {
  auto store = calibration::open_store("sqlite://" + (scratch_dir("commission-esc-delay") / "cal.sqlite").string());
  const std::vector<Motor> quad = {{30, 50, 5, 120, 3}, {40, 60, 8, 120, 3}, {25, 45, 3, 120, 3}, {60, 90, 11, 120, 3}};
  const auto measured = airframe("quad-tacho", quad, true, 1200, ", esc_model: esc-t60");
  Session first_session(mock_can_session(24));
  auto first = procedures::commission::run(first_session, measured, store.get());
  const auto first_json = first.to_json();
  REQUIRE(first_json["outcome"] == "characterized");  // commissioning has no limits to judge
  const nlohmann::json* stored = nullptr;
  for (const auto& c : first_json["results"]["calibration"]) {
    if (c["key"] == "esc-t60") {
      stored = &c;
    }
  }
  REQUIRE(stored != nullptr);
  INFO((*stored).dump());
  CHECK((*stored)["kind"] == "sensor_model");
  CHECK((*stored)["quantity"] == "telemetry_delay_ms");
  CHECK(covers(*stored, kTelemetryDelayMs));
  procedures::commission::store_results(*store, first);

  const auto hex = airframe("hex-stored", kHexacopter, false, 1400, ", esc_model: esc-t60");
  Session second_session(mock_can_session(25));
  const auto j = procedures::commission::run(second_session, hex, store.get()).to_json();
  REQUIRE(j["outcome"] == "characterized");  // commissioning has no limits to judge
  int covered = 0;
  for (std::size_t i = 0; i < kHexacopter.size(); ++i) {
    const auto& m = motor(j, i);
    INFO("motor " << i << ": " << m.dump());
    CHECK(m["dead_time_reference"] == "command_to_motor");
    CHECK(m["telemetry_delay"]["source"] == "calibration_store");
    CHECK(m["telemetry_delay"]["record_id"] == first_json["record_id"]);
    CHECK(m["telemetry_delay"]["esc_model"] == "esc-t60");
    covered += covers(m["dead_time_ms"], kHexacopter[i].dead_time_ms) ? 1 : 0;
  }
  CHECK(covered >= 5);

  // Without the store the same airframe cannot know the delay.
  Session third_session(mock_can_session(25));
  const auto unknown = procedures::commission::run(third_session, hex).to_json();
  CHECK(motor(unknown, 0)["dead_time_reference"] == "command_to_telemetry");
}

TEST_CASE("airframe: a declared telemetry delay is checked like any key") {
  const auto parse = [](const std::string& keys) {
    return config::Airframe::parse(config::ConfigNode::from_string(
        "airframe: x\nmotors:\n  - {position: a, esc_node_id: 1, serial: S" + keys + "}\n", "delay.yaml"));
  };
  const auto declared = parse(", esc_model: blheli-45, telemetry_delay_ms: 3");
  REQUIRE(declared.motors()[0].telemetry_delay);
  CHECK(declared.motors()[0].telemetry_delay->ms == 3.0);
  CHECK(declared.motors()[0].telemetry_delay->sigma_ms == 1.5);  // default: half the delay
  CHECK(declared.motors()[0].esc_model == "blheli-45");
  CHECK_THROWS_WITH(parse(", telemetry_delay_ms: -1"),
                    Catch::Contains("delay.yaml:3:") && Catch::Contains("telemetry_delay_ms"));
  CHECK_THROWS_WITH(parse(", telemetry_delay_sigma_ms: 1"), Catch::Contains("telemetry_delay_ms beside it"));
}
