// Every procedure can be stopped (Ctrl-C, SIGTERM, a watchdog): it ends at its next step with what
// it has, its motors commanded to zero, and a partial record whose reason is "interrupted". Here the
// stop comes from an event of the simulated world at a chosen simulated time, as a signal's flag
// would be seen by the runtime between two slices of a wait.

#include <catch2/catch.hpp>

#include <string>

#include "core/config/airframe.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "procedures/clock_sync/clock_sync.hpp"
#include "procedures/commission/commission.hpp"
#include "procedures/monitor/monitor_procedure.hpp"
#include "procedures/pipeline_latency/pipeline_latency.hpp"
#include "procedures/pps/pps_procedure.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "tests/procedures/commission/commission_fixtures.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/schema.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using nlohmann::json;

namespace {

SessionOptions demo_bench() {
  return SessionOptions{.bench_path = test::source_path("fixtures/benches/mock.yaml"),
                        .out_dir = test::scratch_dir("interrupted").string(),
                        .seed = 3,
                        .quiet = true};
}

/// Asks the session's run to stop at `at_s` simulated seconds.
void stop_at(Session& session, double at_s) {
  session.world()->scheduler().schedule_at(SimTime::from_epoch(from_seconds(at_s)),
                                           [&session] { session.runtime().request_stop(); });
}

void check_interrupted(const json& rec, const std::string& tag) {
  INFO(rec["notes"].dump() << " " << rec["phases"].dump());
  CHECK(rec["outcome"] == "aborted");
  CHECK(rec["partial"] == true);
  CHECK_THAT(rec["notes"].dump(), Catch::Contains("partial: interrupted"));
  CHECK(test::validate_record_json(rec, "interrupted-" + tag) == 0);
}

}  // namespace

TEST_CASE("interrupted: clock sync keeps the seconds before the stop") {
  Session session(demo_bench());
  stop_at(session, 30.0);
  procedures::clock_sync::SyncOptions o;
  o.duration = seconds(600);
  const auto run = procedures::clock_sync::run(session, o);
  check_interrupted(run.record.to_json(), "clock-sync");
  CHECK(run.seconds.size() >= 28);
  CHECK(run.seconds.size() <= 31);
  CHECK(session.runtime().now() < HostTime::from_ns(seconds(32).count()));
}

TEST_CASE("interrupted: PPS analyses the pulses before the stop") {
  Session session(demo_bench());
  stop_at(session, 40.0);
  procedures::pps::PpsOptions o;
  o.duration = seconds(600);
  const auto rec = procedures::pps::run(session, o).to_json();
  check_interrupted(rec, "pps");
  const auto pulses = rec["results"]["sources"][0]["pulses"].get<int>();
  CHECK(pulses >= 35);
  CHECK(pulses <= 41);
}

TEST_CASE("interrupted: trigger sync fits the triggers before the stop") {
  Session session(demo_bench());
  // The rig's sync converges first (about 26 s on the burst schedule); then 20 Hz of triggers.
  stop_at(session, 45.0);
  procedures::trigger_sync::TriggerSyncOptions o;
  o.triggers = 1200;  // a minute at 20 Hz
  const auto rec = procedures::trigger_sync::run(session, o).to_json();
  check_interrupted(rec, "trigger-sync");
  const auto triggers = rec["results"]["triggers"].get<std::size_t>();
  CHECK(triggers > 100);
  CHECK(triggers < 600);
  CHECK(rec["results"].contains("camera_clock"));
}

TEST_CASE("interrupted: camera latency stops flashing") {
  Session session(demo_bench());
  stop_at(session, 25.0);
  const auto rec =
      procedures::camera_latency::run(session, procedures::camera_latency::Options{.flashes = 2000}).to_json();
  check_interrupted(rec, "camera-latency");
  CHECK(session.runtime().now() < HostTime::from_ns(seconds(27).count()));
}

TEST_CASE("interrupted: commissioning commands zero, skips the motors left and says why") {
  Session session(demo_bench());
  const auto airframe = config::Airframe::load(test::source_path("fixtures/airframes/quad-mock.yaml"));
  auto hw = procedures::commission::open_hardware(session, airframe);
  stop_at(session, session.runtime().now().seconds() + 5.0);  // during the first motor's steps
  const auto rec = procedures::commission::run(session, airframe, hw).to_json();
  check_interrupted(rec, "commission");
  int skipped = 0;
  for (const auto& m : rec["results"]["motors"]) {
    skipped += m["status"] == "skipped" ? 1 : 0;
  }
  CHECK(skipped >= 1);
  for (const auto& esc : test::mock_escs(hw)) {
    CHECK(esc->throttle() == 0.0);
  }
}

TEST_CASE("interrupted: pipeline latency keeps its histogram so far") {
  Session session(demo_bench());
  stop_at(session, 20.0);
  const auto rec = procedures::pipeline_latency::run(session, {.duration = seconds(600)}).to_json();
  check_interrupted(rec, "pipeline-latency");
  CHECK(rec["measurements"].size() >= 3);
}

TEST_CASE("interrupted: monitor ends at its next second") {
  Session session(demo_bench());
  stop_at(session, 5.5);
  int lines = 0;
  procedures::monitor::Options o;
  o.duration = seconds(600);
  o.on_health = [&lines](const procedures::monitor::AdapterHealth&) { ++lines; };
  (void)procedures::monitor::run(session, o);
  CHECK(session.runtime().now() < HostTime::from_ns(seconds(7).count()));
  CHECK(lines > 0);
  CHECK(lines <= 2 * 6);  // two adapters, at most six seconds
}
