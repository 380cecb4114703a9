// `timerig db` end to end: the built binary against a store in a temporary folder.

#include <sys/wait.h>
#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>

#include "tests/calibration/record_builder.hpp"
#include "tests/calibration/store_fixture.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/schema.hpp"

using namespace timerig;

namespace {

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

class Cli {
 public:
  Cli() : dir_(std::filesystem::path(store_.sqlite_path()).parent_path()) {}

  Run operator()(const std::string& args) const {
    const auto r = test::run_timerig(fmt::format("db --db {} {}", store_.url(), args));
    return {r.exit_code, r.out, r.err};
  }

  std::string write(const std::string& name, const nlohmann::json& record) const {
    const auto path = (dir_ / name).string();
    std::ofstream(path) << record.dump(2);
    return path;
  }

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  [[nodiscard]] const std::string& db_path() const { return store_.sqlite_path(); }

 private:
  test::TestStore store_;
  std::filesystem::path dir_;
};

}  // namespace

TEST_CASE("the records the tests build pass the record schema") {
  CHECK(test::validate_record_json(test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors()), "motor") ==
        0);
  CHECK(test::validate_record_json(test::camera_record("2026-01-10T09:00:00.000Z", "imx296", 8200, 41000), "camera") ==
        0);
  auto bad = test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors());
  bad["results"]["calibration"][0]["kind"] = "airframe_unit";
  CHECK(test::validate_record_json(bad, "bad-kind") != 0);  // the store's check and the schema agree
}

TEST_CASE("timerig db: import, units, show, history, drift and export") {
  Cli db;
  const auto jan = db.write("jan.json", test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors()));
  auto motors = test::quad_mock_motors();
  motors[3].tau_up_ms = 55.0;
  const auto feb = db.write("feb.json", test::motor_record("2026-02-10T09:00:00.000Z", motors));
  const auto cam = db.write("cam.json", test::camera_record("2026-01-11T09:00:00.000Z", "imx296-global", 8200, 41000));

  auto r = db(fmt::format("import {} {} {}", jan, feb, cam));
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("8 value(s) for MOT-A1001, MOT-A1002, MOT-A1003, MOT-A1004"));

  r = db("units --json");
  REQUIRE(r.code == 0);
  const auto units = nlohmann::json::parse(r.out);
  CHECK(units.size() == 5);
  r = db("show MOT-A1004 --json");
  REQUIRE(r.code == 0);
  const auto shown = nlohmann::json::parse(r.out);
  CHECK(shown["unit"]["position"] == "rear_right");
  CHECK(shown["latest"][0]["value"] == 55.0);
  r = db("show MOT-A1004");
  CHECK_THAT(r.out,
             Catch::Contains("tau_up_ms") && Catch::Contains("55 ms ± 0.4") && Catch::Contains("rig SIM-RIG-0001"));
  r = db("history MOT-A1004");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("+14 ms from 41 (+34.1%)"));
  r = db("--json history MOT-A1004");
  CHECK(nlohmann::json::parse(r.out).size() == 2);

  r = db("drift");
  CHECK(r.code == 1);  // a finding, like a measurement out of its limits
  CHECK_THAT(r.out, Catch::Contains("MOT-A1004") && Catch::Contains("vs previous 41"));
  r = db("drift --json --tolerance 0.5 --population-tolerance 0.9");
  CHECK(r.code == 0);
  CHECK(nlohmann::json::parse(r.out).empty());

  const auto sdf = (db.dir() / "motors.sdf").string();
  r = db(fmt::format("export --format gz-sim --airframe quad-mock-0001 --out {}", sdf));
  REQUIRE(r.code == 0);
  CHECK_THAT(test::slurp(sdf), Catch::Contains("<timeConstantUp>0.055</timeConstantUp>"));
  r = db("export --format gazebo-classic --airframe quad-mock-0001");
  CHECK_THAT(r.out, Catch::Contains("libgazebo_motor_model.so"));
  // A model patched in place: its rear_right motor (rotor 3) gets the recommissioned 55 ms.
  const auto model = test::source_path("fixtures/models/timerig_quad_x500/model.sdf");
  const auto patched = (db.dir() / "x500.sdf").string();
  r = db(fmt::format("export --format gz-sim --airframe quad-mock-0001 --model {} --out {}", model, patched));
  REQUIRE(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("motor 3 (rotor_3_joint): unit MOT-A1004 at rear_right: timeConstantUp 0.055 s"));
  const std::string in_text = test::slurp(model);
  const std::string out_text = test::slurp(patched);
  CHECK(std::count(out_text.begin(), out_text.end(), '\n') == std::count(in_text.begin(), in_text.end(), '\n'));
  CHECK_THAT(out_text, Catch::Contains("<timeConstantUp>0.055</timeConstantUp>") &&
                           Catch::Contains("<!-- rotor 3: PX4 motor 4 -->"));
  r = db(fmt::format("export --format gz-sim --airframe quad-mock-0001 --model {}",
                     test::source_path("fixtures/models/timerig_quad_iris/timerig_quad_iris.sdf")));
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("use --format gazebo-classic"));
  r = db(fmt::format("export --format csv --model {}", model));
  CHECK(r.code == 2);
  r = db("export --format kalibr");
  CHECK_THAT(r.out, Catch::Contains("timeshift_cam_imu: 0.0082"));
  r = db("export --format csv");
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1 + 18);
  r = db("export");
  CHECK(nlohmann::json::parse(r.out)["records"].size() == 3);
}

TEST_CASE("timerig db: exit 2 for bad input, 3 for a broken store") {
  Cli db;
  const auto jan = db.write("jan.json", test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors()));
  REQUIRE(db(fmt::format("import {}", jan)).code == 0);

  auto r = db(fmt::format("import {}", jan));
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("jan.json") && Catch::Contains("already imported"));
  r = db("show MOT-Z0000");
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("unknown unit or model 'MOT-Z0000'"));
  const auto broken = (db.dir() / "broken.json").string();
  std::ofstream(broken) << "{\"schema_version\": 1, ";
  r = db(fmt::format("import {} {}", broken, jan));
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("broken.json: not a JSON record"));
  r = db("import /nonexistent/record.json");
  CHECK(r.code == 2);
  r = db("export --format px4-params");
  CHECK(r.code == 2);
  r = db("export --format gz-sim");
  CHECK_THAT(r.err, Catch::Contains("--airframe NAME is required"));
  r = db("drift --tolerance -1");
  CHECK(r.code == 2);

  const std::string argv_password = fmt::format(
      "{} db --db postgresql://lab:secret@localhost/timerig units 2>&1 >/dev/null", test::binary_path("timerig"));
  CHECK(WEXITSTATUS(std::system(argv_password.c_str())) == 2);

  std::ofstream(db.db_path(), std::ios::trunc) << std::string(4096, 'x');
  r = db("units");
  CHECK(r.code == 3);
  CHECK_THAT(r.err, Catch::Contains("corrupt"));
}

TEST_CASE("timerig db import DIR stores the folder's new records and skips the others") {
  Cli db;
  const auto folder = db.dir() / "session";
  std::filesystem::create_directories(folder);
  const auto jan = test::motor_record("2026-01-10T09:00:00.000Z", test::quad_mock_motors());
  std::ofstream(folder / "motor_step-a.json") << jan.dump();
  std::ofstream(folder / "led_latency-b.json")
      << test::camera_record("2026-01-11T09:00:00.000Z", "imx296-global", 8200, 41000).dump();
  std::ofstream(folder / "report-data.json") << R"({"plots": []})";
  auto r = db(fmt::format("import {} --json", folder.string()));
  REQUIRE(r.code == 0);
  auto j = nlohmann::json::parse(r.out);
  CHECK(j["imported"] == 2);
  CHECK(j["values_stored"] == 10);
  std::ofstream(folder / "motor_step-c.json")
      << test::motor_record("2026-02-10T09:00:00.000Z", test::quad_mock_motors()).dump();
  r = db(fmt::format("import {} --json", folder.string()));
  j = nlohmann::json::parse(r.out);
  CHECK(j["imported"] == 1);
  CHECK(j["already_stored"] == 2);
  CHECK(nlohmann::json::parse(db("history MOT-A1001 --json").out).size() == 2);
}
