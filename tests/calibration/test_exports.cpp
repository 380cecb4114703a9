// Exports from a store: SDF motor plugins per airframe, Kalibr-style camera timing, CSV and JSON.

#include <yaml-cpp/yaml.h>
#include <catch2/catch.hpp>

#include <fstream>
#include <regex>
#include <sstream>

#include "calibration/exports.hpp"
#include "calibration/store.hpp"
#include "core/errors.hpp"
#include "tests/calibration/record_builder.hpp"
#include "tests/calibration/store_fixture.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::calibration;

namespace {

/// The text of element `name` inside the plugin block of rotor `n`.
std::string element(const std::string& sdf, int n, const std::string& name) {
  const auto joint = sdf.find(fmt::format("<jointName>rotor_{}_joint</jointName>", n));
  REQUIRE(joint != std::string::npos);
  const auto begin = sdf.rfind("<plugin", joint);
  const auto end = sdf.find("</plugin>", joint);
  const std::string block = sdf.substr(begin, end - begin);
  std::smatch m;
  REQUIRE(std::regex_search(block, m, std::regex("<" + name + ">([^<]*)</" + name + ">")));
  return m[1];
}

/// Well-formed XML (the fragment wrapped in one root), checked by Python's XML parser.
bool well_formed(const std::string& fragment) {
  const std::string path = test::scratch_dir("sdf") / "fragment.xml";
  {
    std::ofstream out(path);
    out << "<model name='x'>" << fragment << "</model>";
  }
  const std::string cmd = "/usr/bin/python3 -c 'import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])' " + path;
  const int status = std::system(cmd.c_str());
  std::filesystem::remove(path);
  return status == 0;
}

std::vector<StoredValue> commissioned_twice(test::TestStore& t) {
  auto store = open_store(t.url());
  store->import_record(test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors()));
  auto motors = test::quad_mock_motors();
  motors[3].tau_up_ms = 44.5;  // MOT-A1004, rear_right, recommissioned
  store->import_record(test::motor_record("2026-02-10T09:00:00.000Z", motors));
  store->import_record(test::camera_record("2026-01-11T09:00:00.000Z", "imx296-global", 8200.0, 41000.0));
  return store->all_values();
}

}  // namespace

TEST_CASE("SDF exports carry each unit's latest time constants in seconds on its PX4 rotor") {
  test::TestStore t;
  const auto values = commissioned_twice(t);
  for (const auto flavor : {SdfFlavor::gazebo_classic, SdfFlavor::gz_sim}) {
    const std::string sdf = export_sdf(values, "quad-mock-0001", flavor);
    INFO(sdf);
    CHECK(well_formed(sdf));
    const std::string filename = flavor == SdfFlavor::gazebo_classic
                                     ? "filename='libgazebo_motor_model.so'"
                                     : "filename=\"gz-sim-multicopter-motor-model-system\"";
    std::size_t plugins = 0;
    for (auto pos = sdf.find(filename); pos != std::string::npos; pos = sdf.find(filename, pos + 1)) {
      ++plugins;
    }
    CHECK(plugins == 4);
    // PX4 quad-x numbering: 0 front_right, 1 rear_left, 2 front_left, 3 rear_right.
    CHECK(std::stod(element(sdf, 0, "timeConstantUp")) == Approx(0.032));
    CHECK(std::stod(element(sdf, 0, "timeConstantDown")) == Approx(0.055));
    CHECK(std::stod(element(sdf, 1, "timeConstantUp")) == Approx(0.035));
    CHECK(std::stod(element(sdf, 2, "timeConstantDown")) == Approx(0.052));
    CHECK(std::stod(element(sdf, 3, "timeConstantUp")) == Approx(0.0445));  // the recommissioning
    CHECK(std::stod(element(sdf, 3, "timeConstantDown")) == Approx(0.070));
    CHECK(element(sdf, 3, "motorNumber") == "3");
    CHECK(element(sdf, 0, "turningDirection") == "ccw");
    CHECK(element(sdf, 2, "turningDirection") == "cw");
    CHECK(element(sdf, 1, "linkName") == "rotor_1");
    CHECK(sdf.find("MOT-A1004") != std::string::npos);
  }
  CHECK(element(export_sdf(values, "quad-mock-0001", SdfFlavor::gz_sim), 0, "motorType") == "velocity");
  CHECK(element(export_sdf(values, "quad-mock-0001", SdfFlavor::gazebo_classic), 2, "motorSpeedPubTopic") ==
        "/motor_speed/2");
}

TEST_CASE("SDF export refuses what it cannot map") {
  test::TestStore t;
  auto values = commissioned_twice(t);
  CHECK_THROWS_WITH(export_sdf(values, "quad-9999", SdfFlavor::gz_sim),
                    Catch::Contains("unknown airframe 'quad-9999'"));
  auto odd = values;
  for (auto& s : odd) {
    if (s.value.key == "MOT-A1002") {
      s.value.position = "tail";
    }
  }
  CHECK_THROWS_WITH(export_sdf(odd, "quad-mock-0001", SdfFlavor::gz_sim), Catch::Contains("position 'tail'"));
  std::vector<StoredValue> no_down;
  for (const auto& s : values) {
    if (!(s.value.key == "MOT-A1003" && s.value.quantity == "tau_down_ms")) {
      no_down.push_back(s);
    }
  }
  CHECK_THROWS_WITH(export_sdf(no_down, "quad-mock-0001", SdfFlavor::gazebo_classic),
                    Catch::Contains("MOT-A1003") && Catch::Contains("tau_down"));
  auto bad_unit = values;
  for (auto& s : bad_unit) {
    if (s.value.key == "MOT-A1001") {
      s.value.unit = "furlong";
    }
  }
  CHECK_THROWS_AS(export_sdf(bad_unit, "quad-mock-0001", SdfFlavor::gz_sim), BadInput);
}

TEST_CASE("the Kalibr-style file gives timeshift_cam_imu in seconds per camera model") {
  test::TestStore t;
  const auto values = commissioned_twice(t);
  const YAML::Node y = YAML::Load(export_kalibr(values));
  REQUIRE(y["cam0"]);
  CHECK_FALSE(y["cam1"]);
  CHECK(y["cam0"]["camera_model_name"].as<std::string>() == "imx296-global");
  CHECK(y["cam0"]["timeshift_cam_imu"].as<double>() == Approx(0.0082));
  CHECK(y["cam0"]["timerig"]["latency_p99_us"]["value"].as<double>() == 41000.0);
  CHECK(y["cam0"]["timerig"]["latency_p99_us"]["uncertainty"].as<double>() == 150.0);
  std::vector<StoredValue> motors_only;
  std::copy_if(values.begin(), values.end(), std::back_inserter(motors_only),
               [](const StoredValue& s) { return s.value.kind != "sensor_model"; });
  CHECK_THROWS_AS(export_kalibr(motors_only), BadInput);
}

TEST_CASE("CSV and JSON exports hold every value with its provenance") {
  test::TestStore t;
  auto values = commissioned_twice(t);
  values[0].provenance.bench = "bench, \"north\"";  // a field that needs quoting
  const std::string csv = export_csv(values);
  std::istringstream lines(csv);
  std::string header;
  std::getline(lines, header);
  const auto columns = std::count(header.begin(), header.end(), ',') + 1;
  CHECK(columns == 25);
  std::size_t rows = 0;
  std::string line;
  while (std::getline(lines, line)) {
    ++rows;
  }
  CHECK(rows == values.size());
  CHECK(csv.find("\"bench, \"\"north\"\"\"") != std::string::npos);

  auto store = open_store(t.url());
  const auto j = export_json(store->all_values(), store->all_records(), store->schema_version());
  CHECK(j["store_schema_version"] == kSchemaVersion);
  CHECK(j["values"].size() == 18);
  CHECK(j["records"].size() == 3);
  CHECK(j["values"][0]["provenance"]["record_id"] == j["records"][0]["record_id"]);
}
