#include <algorithm>
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "core/errors.hpp"
#include "procedures/commission/commission.hpp"
#include "tests/procedures/commission/commission_fixtures.hpp"
#include "tests/support/sanitized_build.hpp"
#include "tests/support/schema.hpp"

using namespace timerig;
using namespace timerig::test;

namespace {
const nlohmann::json& motor_result(const nlohmann::json& results, const std::string& serial) {
  for (const auto& m : results["motors"]) {
    if (m["serial"] == serial) {
      return m;
    }
  }
  FAIL("no result for " << serial);
  return results;
}

bool covers(const nlohmann::json& e, double truth) {
  return e["ci95_low"].get<double>() <= truth && truth <= e["ci95_high"].get<double>();
}
}  // namespace

TEST_CASE("commission: random mock airframes recover tau within 3 % and dead time within 1 ms, 95 % intervals cover") {
  constexpr int kSeeds = test::seeds_for_build(8, 2);
  int intervals = 0;
  int covered = 0;
  double worst_tau = 0;
  double worst_dead_ms = 0;
  std::uint64_t lost = 0;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    std::vector<MotorTruth> truth;
    const auto airframe = random_airframe(seed, truth);
    Session session(mock_session(seed));
    const auto rec = procedures::commission::run(session, airframe);
    const auto j = rec.to_json();
    CHECK(j["outcome"] == "characterized");  // time constants have no limits to pass
    // The bench has a rig: the photodiode edges are the rig's input captures, through its sync.
    CHECK(j["results"]["tachometer_capture"] == "rig");
    CHECK(j["rig"]["serial"] == "SIM-RIG-0001");
    for (const auto& t : truth) {
      INFO("seed " << seed << " motor " << t.serial << " truth tau_up " << t.tau_up_ms << " tau_down " << t.tau_down_ms
                   << " dead " << t.dead_time_ms);
      const auto& m = motor_result(j["results"], t.serial);
      REQUIRE(m["status"] == "ok");
      CHECK(m["rpm_source"] == "tachometer");
      CHECK(std::abs(m["tau_up_ms"]["value"].get<double>() / t.tau_up_ms - 1) < 0.03);
      CHECK(std::abs(m["tau_down_ms"]["value"].get<double>() / t.tau_down_ms - 1) < 0.03);
      CHECK(std::abs(m["dead_time_ms"]["value"].get<double>() - t.dead_time_ms) < 1.0);
      CHECK(m["tachometer_sync_uncertainty_us"].get<double>() < 60.0);
      worst_tau = std::max({worst_tau, std::abs(m["tau_up_ms"]["value"].get<double>() / t.tau_up_ms - 1),
                            std::abs(m["tau_down_ms"]["value"].get<double>() / t.tau_down_ms - 1)});
      worst_dead_ms = std::max(worst_dead_ms, std::abs(m["dead_time_ms"]["value"].get<double>() - t.dead_time_ms));
      lost += m["tachometer_lost_edges"].get<std::uint64_t>();
      covered += covers(m["tau_up_ms"], t.tau_up_ms) + covers(m["tau_down_ms"], t.tau_down_ms) +
                 covers(m["dead_time_ms"], t.dead_time_ms);
      intervals += 3;
    }
    if (seed == 1) {
      CHECK(test::validate_record_json(j, "commission-random") == 0);
      CHECK(j["results"]["calibration"].size() == 3 * truth.size());
      CHECK(j["raw"]["plots"].size() == 2 * truth.size());
    }
  }
  WARN(covered << " of " << intervals << " 95 % intervals cover the truth; worst tau error " << worst_tau * 100
               << " %, worst dead time error " << worst_dead_ms << " ms; " << lost
               << " tachometer edges lost on the rig link and counted around");
  if (!test::kSanitizedBuild) {  // a rate over the eight airframes' intervals, not over two
    CHECK(intervals >= 100);
    CHECK(covered >= 0.9 * intervals);
  }
}

namespace {
// Four motors, the first one faulty (when `fault` names mock keys) (it runs first: settle 1.5 s, then its first step
// at 1.5 s).
config::Airframe faulty_airframe(const std::string& fault, std::vector<MotorTruth>& truth) {
  std::string yaml = airframe_header("faulty", true, 1000);
  truth = {{"F-0", 40, 70, 5, fault.empty() ? "" : ", " + fault},
           {"F-1", 30, 55, 6, ""},
           {"F-2", 60, 90, 12, ""},
           {"F-3", 25, 45, 2, ""}};
  for (std::size_t i = 0; i < truth.size(); ++i) {
    yaml += motor_yaml(static_cast<int>(i), truth[i], 200, 3, 4, 30);
  }
  return config::Airframe::parse(config::ConfigNode::from_string(yaml, "faulty.yaml"));
}

void check_others_complete(const nlohmann::json& j, const std::vector<MotorTruth>& truth) {
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const auto& m = motor_result(j["results"], truth[i].serial);
    CHECK(m["status"] == "ok");
    CHECK(std::abs(m["tau_up_ms"]["value"].get<double>() / truth[i].tau_up_ms - 1) < 0.03);
    CHECK(std::abs(m["dead_time_ms"]["value"].get<double>() - truth[i].dead_time_ms) < 1.0);
  }
  CHECK(j["results"]["calibration"].size() == 3 * (truth.size() - 1));  // nothing stored for the faulty unit
  CHECK(j["outcome"] == "aborted");
  CHECK(j["partial"] == true);
  CHECK(j["phases"][0]["status"] == "aborted");
  CHECK(test::validate_record_json(j, "commission-fault") == 0);
}
}  // namespace

TEST_CASE("commission: telemetry lost mid-step aborts that motor with zero throttle, the others complete") {
  std::vector<MotorTruth> truth;
  const auto airframe = faulty_airframe("telemetry_loss_at_s: 2.0", truth);
  Session session(mock_can_session(11));
  auto hw = procedures::commission::open_hardware(session, airframe);
  const auto rec = procedures::commission::run(session, airframe, hw);
  const auto j = rec.to_json();
  const auto& m = motor_result(j["results"], "F-0");
  CHECK(m["status"] == "aborted");
  CHECK_THAT(m["reason"].get<std::string>(), Catch::Contains("telemetry lost"));
  CHECK(j["results"]["tachometer_capture"] == "mock_line");  // no rig on this stand
  CHECK_THAT(j["phases"][0]["message"].get<std::string>(), Catch::Contains("zero throttle commanded"));
  // Ground truth: the ESC was commanded to zero and its motor stopped.
  CHECK(test::mock_escs(hw)[0]->throttle() == 0.0);
  CHECK(test::mock_escs(hw)[0]->model().target() == 0.0);
  CHECK(test::mock_escs(hw)[0]->model().rpm_at(sim::to_sim(session.runtime().now())) < 1.0);
  // It was stopped within the telemetry timeout (100 ms) plus one command period: the motor's
  // phase ended about 2.1 s in, plus the 0.5 s of zero commands.
  CHECK(j["phases"][0]["ended_s"].get<double>() == Approx(2.0 + 0.1 + 0.5).margin(0.05));
  check_others_complete(j, truth);
}

TEST_CASE("commission: a stuck ESC is caught by its missing response and reported still spinning") {
  std::vector<MotorTruth> truth;
  const auto airframe = faulty_airframe("stuck_at_s: 2.0", truth);
  Session session(mock_can_session(12));
  auto hw = procedures::commission::open_hardware(session, airframe);
  const auto j = procedures::commission::run(session, airframe, hw).to_json();
  const auto& m = motor_result(j["results"], "F-0");
  CHECK(m["status"] == "aborted");
  CHECK_THAT(m["reason"].get<std::string>(), Catch::Contains("not following commands"));
  CHECK_THAT(m["reason"].get<std::string>(), Catch::Contains("still at"));
  check_others_complete(j, truth);
}

TEST_CASE("commission: over-current aborts the motor at the step that draws it") {
  std::vector<MotorTruth> truth;
  // 600 A at rpm_max, growing with rpm cubed: 0.35 throttle draws 26 A, 0.45 draws 55 A (limit 40).
  const auto airframe = faulty_airframe("current_at_max_a: 600", truth);
  Session session(mock_can_session(13));
  auto hw = procedures::commission::open_hardware(session, airframe);
  const auto j = procedures::commission::run(session, airframe, hw).to_json();
  const auto& m = motor_result(j["results"], "F-0");
  CHECK(m["status"] == "aborted");
  CHECK_THAT(m["reason"].get<std::string>(), Catch::Contains("over-current"));
  CHECK(test::mock_escs(hw)[0]->throttle() == 0.0);
  check_others_complete(j, truth);
}

TEST_CASE("commission: levels outside the airframe's throttle limits are rejected before anything spins") {
  const std::string yaml =
      "airframe: x\nlimits: {throttle_max: 0.4}\nsteps: {operating_points: [0.2, 0.35], step: 0.1}\nmotors:\n"
      "  - {position: a, esc_node_id: 1, serial: S, mock: {tau_up_ms: 10, tau_down_ms: 10, rpm_max: 1000, "
      "telemetry_hz: 100}}\n";
  const auto airframe = config::Airframe::parse(config::ConfigNode::from_string(yaml, "limits.yaml"));
  Session session(mock_session(1));
  CHECK_THROWS_WITH(procedures::commission::run(session, airframe),
                    Catch::Contains("limits.yaml:3:") && Catch::Contains("steps.operating_points"));
  const std::string typo =
      "airframe: x\nmotors:\n  - {position: a, esc_node_id: 1, serial: S, mock: {tau_up_ms: 10, tau_dwn_ms: 10}}\n";
  const auto bad = config::Airframe::parse(config::ConfigNode::from_string(typo, "typo.yaml"));
  Session fresh(mock_session(1));  // a session opens its CAN bus once, for the airframe it first ran
  CHECK_THROWS_WITH(procedures::commission::run(fresh, bad), Catch::Contains("tau_dwn_ms"));
}

TEST_CASE("commission: a stop request (Ctrl-C) commands zero at once and skips the remaining motors") {
  std::vector<MotorTruth> truth;
  const auto airframe = faulty_airframe("", truth);  // no fault: the operator stops it
  Session session(mock_can_session(14));
  auto hw = procedures::commission::open_hardware(session, airframe);
  session.world()->scheduler().schedule_at(SimTime::from_ns(2'000'000'000), [&] { session.runtime().request_stop(); });
  const auto j = procedures::commission::run(session, airframe, hw).to_json();
  const auto& first = motor_result(j["results"], "F-0");
  CHECK(first["status"] == "aborted");
  CHECK_THAT(first["reason"].get<std::string>(), Catch::Contains("stopped by the operator"));
  for (std::size_t i = 1; i < truth.size(); ++i) {
    CHECK(motor_result(j["results"], truth[i].serial)["status"] == "skipped");
  }
  CHECK(test::mock_escs(hw)[0]->throttle() == 0.0);
  CHECK(test::mock_escs(hw)[0]->model().target() == 0.0);
  CHECK(j["outcome"] == "aborted");
  CHECK(j["phases"][0]["ended_s"].get<double>() == Approx(2.0 + 0.5).margin(0.03));
  CHECK(test::validate_record_json(j, "commission-stop") == 0);
}
