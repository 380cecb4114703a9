#include <catch2/catch.hpp>

#include <cmath>

#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "tests/support/bench_file.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/schema.hpp"

using namespace timerig;

namespace {
const char* kBench = R"(bench: trigger-test
seed: 5
rig: {driver: sim, serial: SIM-RIG-TS}
trigger: {driver: rig, channel: 1}
camera:
  driver: mock
  model: acme-gs-640
  mock:
    exposure_us: 4000
    height: 480
    line_time_us: 20
    drop_prob: 0.05
    clock: {offset_s: 1000.0, drift_ppm: -12.0}
    trigger: {delay_us: 18, jitter_us: 0.5, latch_jitter_us: 0.1}
)";

/// The test bench whose rig is unplugged at `at_s` simulated seconds.
std::string bench_unplugging_at(const std::string& at_s) {
  std::string bench = kBench;
  const std::string rig_line = "rig: {driver: sim, serial: SIM-RIG-TS}";
  bench.replace(bench.find(rig_line), rig_line.size(),
                "rig: {driver: sim, serial: SIM-RIG-TS, mock: {unplug_at_s: " + at_s + "}}");
  return bench;
}
}  // namespace

TEST_CASE("trigger sync on the mock camera: clock offset within 10 us, drift within 0.5 ppm, delay and drops") {
  Session session(SessionOptions{.bench_path = test::write_bench("trigger", kBench), .out_dir = "/tmp"});
  procedures::trigger_sync::TriggerSyncOptions o;
  o.triggers = 600;
  o.rate_hz = 20;
  const auto rec = procedures::trigger_sync::run(session, o).to_json();
  const auto& r = rec["results"];
  // Truth: camera = 1000 s + t (1 - 12 ppm); at the reference time t_ref, offset = 1e9 us - 12 ppm * t_ref.
  const double t_ref = r["camera_clock"]["reference_host_s"].get<double>();
  const double truth_offset_us = 1000e6 - 12.0 * t_ref;
  CHECK(std::abs(r["camera_clock"]["offset_us"]["value"].get<double>() - truth_offset_us) < 10.0);
  CHECK(std::abs(r["camera_clock"]["drift_ppm"]["value"].get<double>() - (-12.0)) < 0.5);
  CHECK(r["trigger_delay_mean_us"].get<double>() == Approx(18.0).margin(0.2));
  CHECK(r["trigger_jitter_us"].get<double>() == Approx(0.5).epsilon(0.2));
  // About 5 % of 600 frames dropped: every delivered frame matched, every drop counted.
  const auto dropped = r["dropped_frames"].get<std::size_t>();
  CHECK(dropped > 10);
  CHECK(r["matched"].get<std::size_t>() + dropped == 600);
  CHECK(r["frames"] == r["matched"]);
  CHECK(r["unmatched_frames"] == 0);
  CHECK(r["calibration"][0]["kind"] == "sensor_model");
  CHECK(r["calibration"][0]["key"] == "acme-gs-640");
  // The stored delay's uncertainty is one sigma of the estimate (jitter / sqrt(frames)), not the
  // jitter of single frames, which is a quantity of its own.
  const double matched = r["matched"].get<double>();
  const double jitter = r["trigger_jitter_us"].get<double>();
  REQUIRE(r["calibration"].size() == 2);
  CHECK(r["calibration"][0]["quantity"] == "trigger_delay_us");
  CHECK(r["calibration"][0]["uncertainty"].get<double>() == Approx(jitter / std::sqrt(matched)));
  CHECK(r["trigger_delay_estimate_us"]["uncertainty_us"].get<double>() == Approx(jitter / std::sqrt(matched)));
  CHECK(std::abs(r["trigger_delay_estimate_us"]["value"].get<double>() - 18.0) <
        3.0 * r["trigger_delay_estimate_us"]["uncertainty_us"].get<double>());
  CHECK(r["calibration"][1]["quantity"] == "trigger_jitter_us");
  CHECK(r["calibration"][1]["value"].get<double>() == Approx(jitter));
  CHECK(r["calibration"][1]["uncertainty"].get<double>() == Approx(jitter / std::sqrt(2.0 * (matched - 1))));
  CHECK(test::validate_record_json(rec, "trigger-sync") == 0);
}

TEST_CASE("trigger sync: triggers faster than the sensor can take are ignored by it and still matched") {
  // A rolling shutter reads its 480 lines out after the exposure: busy 4 ms + 479 x 20 us = 13.6 ms.
  std::string bench = kBench;
  bench.replace(bench.find("    height: 480\n"), 0, "    shutter: rolling\n");
  Session session(SessionOptions{.bench_path = test::write_bench("trigger-fast", bench), .out_dir = "/tmp"});
  procedures::trigger_sync::TriggerSyncOptions o;
  o.triggers = 200;
  o.rate_hz = 110;  // 9.1 ms period, the sensor is busy 13.6 ms: every other trigger is lost
  const auto rec = procedures::trigger_sync::run(session, o).to_json();
  const auto& r = rec["results"];
  CHECK(r["unmatched_frames"] == 0);
  CHECK(r["matched"] == r["frames"]);
  CHECK(r["matched"].get<int>() < 110);
  CHECK(r["trigger_delay_mean_us"].get<double>() == Approx(18.0).margin(0.3));
}

TEST_CASE("trigger sync through a noisy rig link: the offset error stays inside the reported uncertainty") {
  // The demo bench's rig link: 200 us queueing jitter, 3 % RTT spikes, loss and corruption. The
  // camera's offset against canonical time is then only as good as the rig's clock sync, and the
  // record must say so rather than quote the fit's sub-microsecond sigma.
  Session session(SessionOptions{.bench_path = test::source_path("fixtures/benches/mock.yaml"), .out_dir = "/tmp"});
  procedures::trigger_sync::TriggerSyncOptions o;
  o.triggers = 300;
  o.rate_hz = 10;
  const auto rec = procedures::trigger_sync::run(session, o).to_json();
  const auto& r = rec["results"];
  CHECK(rec["rig"]["serial"] == "SIM-RIG-0001");
  const double t_ref = r["camera_clock"]["reference_host_s"].get<double>();
  const double truth_offset_us = 1000e6 - 12.0 * t_ref;  // mock.yaml: camera clock {offset_s: 1000, drift_ppm: -12}
  const double err = std::abs(r["camera_clock"]["offset_us"]["value"].get<double>() - truth_offset_us);
  const double sigma = r["camera_clock"]["offset_us"]["uncertainty_us"].get<double>();
  CHECK(r["camera_clock"]["sync_uncertainty_us"].get<double>() >
        r["camera_clock"]["fit_offset_sigma_us"].get<double>());
  CHECK(err < 3.0 * sigma);
  CHECK(err < 50.0);
  // Over a 30 s run the sync's slow wander limits the drift too, and its uncertainty says by how much.
  const double drift_err = std::abs(r["camera_clock"]["drift_ppm"]["value"].get<double>() - (-12.0));
  const double drift_sigma = r["camera_clock"]["drift_ppm"]["uncertainty_ppm"].get<double>();
  CHECK(drift_err < 3.0 * drift_sigma);
  CHECK(drift_err < 3.0);
  // A fired report lost on the rig's link still explains its frame.
  CHECK(r["unmatched_frames"] == 0);
  CHECK(r["matched"].get<std::size_t>() + r["dropped_frames"].get<std::size_t>() == 300);
  WARN("offset error " << err << " us (sigma " << sigma << " us), drift error " << drift_err << " ppm (sigma "
                       << drift_sigma << " ppm), " << r["trigger_reports_lost"] << " fired reports lost");
}

TEST_CASE("trigger sync: a rig unplugged mid-run ends the run with a partial record of what came before") {
  Session session(
      SessionOptions{.bench_path = test::write_bench("trigger-unplug", bench_unplugging_at("20")), .out_dir = "/tmp"});
  procedures::trigger_sync::TriggerSyncOptions o;
  o.triggers = 600;  // 30 s of triggers: the rig goes part way through
  o.rate_hz = 20;
  const auto rec = procedures::trigger_sync::run(session, o).to_json();
  CHECK(rec["outcome"] == "aborted");
  CHECK(rec["partial"] == true);
  REQUIRE(rec["phases"].size() >= 1);
  CHECK(rec["phases"][0]["name"] == "acquire");
  CHECK(rec["phases"][0]["status"] == "aborted");
  CHECK_THAT(rec["phases"][0]["message"].get<std::string>(), Catch::Contains("unplugged at 20 s"));
  CHECK(rec["phases"][0]["ended_s"].get<double>() == Approx(20.0).margin(0.1));
  // What was fired before the rig went is still matched and fitted against the truth.
  const auto& r = rec["results"];
  const auto triggers = r["triggers"].get<std::size_t>();
  CHECK(triggers > 50);
  CHECK(triggers < 600);
  CHECK(r["matched"].get<std::size_t>() > 40);
  CHECK(r["unmatched_frames"] == 0);
  const double t_ref = r["camera_clock"]["reference_host_s"].get<double>();
  CHECK(std::abs(r["camera_clock"]["offset_us"]["value"].get<double>() - (1000e6 - 12.0 * t_ref)) < 10.0);
  CHECK(test::validate_record_json(rec, "trigger-sync-unplugged") == 0);
}

TEST_CASE("trigger sync: a rig unplugged before its clock converged gives a partial record with nothing to fit") {
  Session session(SessionOptions{.bench_path = test::write_bench("trigger-unplug-early", bench_unplugging_at("0.5")),
                                 .out_dir = "/tmp"});
  procedures::trigger_sync::TriggerSyncOptions o;
  o.triggers = 100;
  const auto rec = procedures::trigger_sync::run(session, o).to_json();
  CHECK(rec["outcome"] == "aborted");
  CHECK(rec["partial"] == true);
  CHECK(rec["subject"]["model"] == "acme-gs-640");
  CHECK(rec["results"]["triggers"] == 0);
  CHECK_FALSE(rec["results"].contains("camera_clock"));
  CHECK(test::validate_record_json(rec, "trigger-sync-unplugged-early") == 0);
}
