#include <catch2/catch.hpp>

#include "core/config/airframe.hpp"
#include "tests/support/paths.hpp"

using namespace timerig::config;

TEST_CASE("the shipped airframe loads with its motors and limits") {
  const Airframe af = Airframe::load(timerig::test::source_path("fixtures/airframes/quad-mock.yaml"));
  CHECK(af.name() == "quad-mock-0001");
  REQUIRE(af.motors().size() == 4);
  CHECK(af.motors()[1].serial == "MOT-A1002");
  CHECK(af.motors()[1].esc_index == 1);
  CHECK(af.motors()[1].mock.has_value());
  CHECK(af.limits().throttle_max == 0.6);
}

TEST_CASE("airframe mistakes are caught with their key") {
  auto err = [](const std::string& yaml) {
    try {
      Airframe::parse(ConfigNode::from_string(yaml, "af.yaml"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(err("airframe: a\nmotors: []\n"), Catch::Contains("at least one motor"));
  CHECK_THAT(
      err("airframe: a\nmotors:\n  - {position: fr, esc_node_id: 1, serial: S}\n  - {position: rl, esc_node_id: 1, "
          "serial: T}\n"),
      Catch::Contains("motors[1].esc_node_id") && Catch::Contains("not used by another motor"));
  CHECK_THAT(err("airframe: a\nlimits: {throttle_min: 0.5, throttle_max: 0.2}\nmotors:\n  - {position: fr, "
                 "esc_node_id: 1, serial: S}\n"),
             Catch::Contains("limits.throttle_max") && Catch::Contains("above throttle_min"));
  CHECK_THAT(err("airframe: a\nmotors:\n  - {position: fr, esc_node_id: 300, serial: S}\n"),
             Catch::Contains("af.yaml:3") && Catch::Contains("esc_node_id"));
}
