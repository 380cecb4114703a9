// A device lost mid-run ends the procedure cleanly with its partial data flagged: the mock bench's
// rig is unplugged part way through (`rig.mock.unplug_at_s`), and every procedure that uses it
// must come back with a record (outcome aborted, partial, the reason named) holding what it
// measured before, never a crash or an exception that loses it.

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>

#include "core/config/airframe.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "procedures/clock_sync/clock_sync.hpp"
#include "procedures/commission/commission.hpp"
#include "procedures/pps/pps_procedure.hpp"
#include "tests/procedures/commission/commission_fixtures.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/schema.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using nlohmann::json;

namespace {

/// The mock bench whose rig is unplugged at `at_s` simulated seconds.
std::string unplugging_bench(double at_s) {
  std::ifstream in(test::source_path("fixtures/benches/mock.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string rig_mock = "  serial: SIM-RIG-0001\n  mock:\n";
  const auto at = yaml.find(rig_mock);
  REQUIRE(at != std::string::npos);
  yaml.insert(at + rig_mock.size(), "    unplug_at_s: " + std::to_string(at_s) + "\n");
  const auto path = test::scratch_dir("unplugged") / "mock-unplugged.yaml";
  std::ofstream(path) << yaml;
  return path.string();
}

SessionOptions session_options(double unplug_at_s) {
  return SessionOptions{.bench_path = unplugging_bench(unplug_at_s),
                        .out_dir = test::scratch_dir("unplugged-out").string(),
                        .seed = 3,
                        .quiet = true};
}

void check_partial(const json& rec, const std::string& phase) {
  CHECK(rec["outcome"] == "aborted");
  CHECK(rec["partial"] == true);
  bool named = false;
  for (const auto& p : rec["phases"]) {
    if (p["name"] == phase) {
      CHECK(p["status"] == "aborted");
      CHECK_THAT(p["message"].get<std::string>(), Catch::Contains("unplugged at"));
      named = true;
    }
  }
  CHECK(named);
  CHECK(test::validate_record_json(rec, "unplugged-" + rec["procedure"]["name"].get<std::string>()) == 0);
}

json pps_unplugged_at(double at_s) {
  Session session(session_options(at_s));
  procedures::pps::PpsOptions o;
  o.duration = seconds(60);
  return procedures::pps::run(session, o).to_json();
}

}  // namespace

TEST_CASE("rig unplugged: clock sync keeps the seconds before it") {
  Session session(session_options(25));
  procedures::clock_sync::SyncOptions o;
  o.duration = seconds(60);
  const auto run = procedures::clock_sync::run(session, o);
  check_partial(run.record.to_json(), "synchronise");
  CHECK(run.seconds.size() >= 20);
  CHECK(run.seconds.size() < 30);
}

TEST_CASE("rig unplugged: PPS analyses the pulses before it and flags the record") {
  const auto rec = pps_unplugged_at(25);
  check_partial(rec, "acquire");
  // The host's pulses before the rig went (the mock GPS pulses once a second), analysed as usual.
  const auto& host = rec["results"]["sources"][0];
  CHECK(host["clock"] == "host");
  CHECK(host["pulses"].get<int>() >= 23);
  CHECK(host["pulses"].get<int>() <= 26);
  CHECK(host["period_ns"].get<double>() == Approx(1e9).epsilon(1e-6));
  CHECK(rec["results"]["missed_pulses"] == 0);
}

TEST_CASE("rig unplugged: PPS with nothing to analyse yet still gives its partial record") {
  const auto rec = pps_unplugged_at(0.5);
  check_partial(rec, "acquire");
  CHECK_THAT(rec["notes"].dump(), Catch::Contains("nothing analysed"));
}

TEST_CASE("rig unplugged: camera latency keeps its flashes so far") {
  Session session(session_options(25));
  const auto rec =
      procedures::camera_latency::run(session, procedures::camera_latency::Options{.flashes = 2000}).to_json();
  check_partial(rec, "flashes");
}

TEST_CASE("rig unplugged: commissioning stops the motor in hand, skips the rest and says why") {
  // The clock sync converges about 26 s in (burst schedule, 15 us); the second motor runs at 45 s.
  Session session(session_options(45));
  const auto airframe = config::Airframe::load(test::source_path("fixtures/airframes/quad-mock.yaml"));
  procedures::commission::CommissionHardware hw = procedures::commission::open_hardware(session, airframe);
  const auto rec = procedures::commission::run(session, airframe, hw).to_json();
  CHECK(rec["outcome"] == "aborted");
  CHECK(rec["partial"] == true);
  int skipped = 0;
  for (const auto& m : rec["results"]["motors"]) {
    if (m["status"] == "skipped") {
      CHECK_THAT(m["reason"].get<std::string>(), Catch::Contains("unplugged at"));
      ++skipped;
    }
  }
  CHECK(skipped >= 1);
  // Whatever was spinning when the rig went was commanded to zero.
  for (const auto& esc : test::mock_escs(hw)) {
    CHECK(esc->throttle() == 0.0);
  }
  CHECK(test::validate_record_json(rec, "unplugged-commission") == 0);
}
