// End to end on the simulated rig: the clock_sync procedure with the robust estimator against the
// simulator's truth (which the estimator never sees), for the acceptance conditions of the rig:
// drift +/-50 ppm, 200 us queueing jitter, 3 % RTT spikes of 20-50 ms; a tenfold spike burst; a
// rig reset. Then `timerig sync` itself: its outputs, its record against the schema, its errors.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "procedures/clock_sync/clock_sync.hpp"
#include "tests/support/bench_file.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/schema.hpp"

using namespace timerig;

namespace {

std::string write_bench(const std::string& tag, const std::string& mock) {
  return test::write_bench(tag, "bench: " + tag + "\nrig:\n  driver: sim\n  serial: SIM-E2E\n  mock:\n" + mock);
}

std::string acceptance_mock(double drift_ppm, const std::string& extra_link = "", const std::string& extra = "") {
  std::ostringstream m;
  m << "    offset_s: 12.5\n    drift_ppm: " << drift_ppm << "\n    random_walk_ppm: 0.002\n"
    << extra
    << "    link: {latency_us: 400, jitter_us: 200, spike_prob: 0.03, spike_ms: [20, 50], asymmetry_us: 0,"
       " loss_prob: 0.005, corrupt_prob: 0.002"
    << extra_link << "}\n";
  return m.str();
}

procedures::clock_sync::SyncRun run(const std::string& bench, std::uint64_t seed, Duration duration = seconds(600)) {
  SessionOptions so;
  so.bench_path = bench;
  so.seed = seed;
  so.quiet = true;
  so.out_dir = test::scratch_dir("sync-out").string();
  Session session(so);
  procedures::clock_sync::SyncOptions options;
  options.duration = duration;
  return procedures::clock_sync::run(session, options);
}

}  // namespace

// How fast the simulated world runs is the sim-world benchmark's business, not a test's.
TEST_CASE("sim rig sync: 600 simulated seconds, drift found, spikes refused") {
  for (const double drift : {50.0, -50.0}) {
    const auto r = run(write_bench("sim", acceptance_mock(drift)), 1);
    CAPTURE(drift);
    REQUIRE(r.summary.seconds == 600);
    REQUIRE(r.summary.convergence_time_s.has_value());
    CHECK(r.summary.final.converged);
    CHECK(r.summary.final.drift_ppm == Approx(drift).margin(0.5));
    CHECK(r.summary.rejected > 0);  // the spikes were seen and refused
    // Bursts of 4 at 4 Hz: 9600 sent, ~1 % lost or corrupted on the way.
    const double sent = 600 * rig::kDefaultSyncSchedule.exchanges_per_s();
    CHECK(static_cast<double>(r.summary.exchanges) > 0.97 * sent);
    CHECK(static_cast<double>(r.summary.exchanges) <= sent);
  }
}

// The rig's acceptance numbers, with the default acquisition rate (4 Hz until converged, 1 Hz after).
TEST_CASE("acceptance: drift +/-50 ppm, 200 us jitter, 3 % spikes: p99 error < 50 us, converged within 30 s") {
  for (const double drift : {50.0, -50.0}) {
    for (const std::uint64_t seed : {1, 2, 3}) {
      CAPTURE(drift, seed);
      const auto r = run(write_bench("accept", acceptance_mock(drift)), seed);
      const auto& s = r.summary;
      REQUIRE(s.convergence_time_s.has_value());
      CHECK(*s.convergence_time_s <= 30.0);
      REQUIRE(s.p99_error_us.has_value());
      CHECK(*s.p99_error_us < 50.0);
      // An honest one-sigma: |error| > 3 sigma in at most 1 % of the converged seconds.
      CHECK(s.band_checked > 500);
      CHECK(static_cast<double>(s.band_violations) <= 0.01 * static_cast<double>(s.band_checked));
    }
  }
}

// At the default settings (bursts of 4 at 4 Hz, the fastest of each used: 16 exchanges a second).
TEST_CASE("a harsh link (450 us, 350 us jitter, 5 % spikes of 10-80 ms, 1 % loss): p99 error <= 25 us on every seed") {
  const std::string mock =
      "    offset_s: -3.25\n    drift_ppm: 41\n    random_walk_ppm: 0.002\n"
      "    link: {latency_us: 450, jitter_us: 350, spike_prob: 0.05, spike_ms: [10, 80], loss_prob: 0.01}\n";
  for (const std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    CAPTURE(seed);
    const auto r = run(write_bench("harsh", mock), seed);
    REQUIRE(r.summary.p99_error_us.has_value());
    CHECK(*r.summary.p99_error_us <= 25.0);
    CHECK(r.summary.bound_violations == 0);
  }
}

TEST_CASE("a tenfold RTT-spike burst does not push the estimate outside its uncertainty band") {
  const auto r = run(
      write_bench("burst", acceptance_mock(-35.0, ", spike_burst: {at_s: 200, duration_s: 120, spike_prob: 0.3}")), 5);
  std::size_t in_burst = 0;
  for (const auto& s : r.seconds) {
    if (s.t_host_s >= 200 && s.t_host_s < 320 && s.converged) {
      ++in_burst;
      REQUIRE(s.truth_offset_us.has_value());
      CHECK(std::abs(s.offset_us - *s.truth_offset_us) <= 3.0 * s.uncertainty_us);
    }
  }
  CHECK(in_burst > 60);  // it kept publishing through most of the burst
  CHECK(r.summary.band_violations == 0);
  CHECK(*r.summary.p99_error_us < 50.0);
}

TEST_CASE("after a simulated rig reset the estimate re-converges onto the new counter") {
  // Hard: the reset is detected, the estimator restarts and converges again onto the new counter.
  const auto r = run(write_bench("reset", acceptance_mock(20.0, "", "    reset_at_s: [250]\n")), 9);
  REQUIRE(r.summary.resets == 1);
  REQUIRE(r.summary.reconvergence_s.size() == 1);
  REQUIRE(r.summary.reconvergence_s[0].has_value());
  CHECK(*r.summary.reconvergence_s[0] <= 60.0);
  // Right after the reset nothing converged is claimed; later seconds track the new truth.
  for (const auto& s : r.seconds) {
    if (s.t_host_s > 250.5 && s.t_host_s < 252) {
      CHECK_FALSE(s.converged);
    }
  }
  const auto& last = r.seconds.back();
  REQUIRE(last.converged);
  CHECK(std::abs(last.offset_us - *last.truth_offset_us) < 50.0);
  CHECK(last.offset_us < 400e6);  // the counter restarted at 250 s: the offset is ~-250 s now
}

TEST_CASE("timerig sync: status lines, JSON lines with truth, exchanges CSV, and a record valid against the schema") {
  const auto dir = test::scratch_dir("sync-cli");
  const std::string bench = write_bench("cli", acceptance_mock(23.0));
  const auto run = test::run_timerig("sync --bench " + bench + " --duration 120s --rate 2 --json-lines " +
                                     (dir / "s.jsonl").string() + " --exchanges-csv " + (dir / "x.csv").string() +
                                     " --out " + (dir / "out").string());
  // 0, or 1 when a measurement (convergence time, p99 error vs truth) is outside its limits.
  REQUIRE((run.exit_code == 0 || run.exit_code == 1));

  std::ifstream lines(dir / "s.jsonl");
  std::string line;
  std::vector<nlohmann::json> seconds;
  while (std::getline(lines, line)) {
    seconds.push_back(nlohmann::json::parse(line));
  }
  REQUIRE(seconds.size() == 120);
  for (const auto& second : seconds) {
    for (const auto* key : {"t_host_s", "offset_us", "drift_ppm", "drift_sigma_ppm", "uncertainty_us", "error_bound_us",
                            "converged", "rtt_us", "truth_offset_us", "truth_drift_ppm"}) {
      REQUIRE(second.contains(key));
    }
  }
  // Offset and truth are in the same frame and units: where the estimate claims convergence they agree.
  const auto last_converged = std::find_if(seconds.rbegin(), seconds.rend(),
                                           [](const nlohmann::json& j) { return j["converged"].get<bool>(); });
  REQUIRE(last_converged != seconds.rend());
  REQUIRE(std::abs((*last_converged)["offset_us"].get<double>() - (*last_converged)["truth_offset_us"].get<double>()) <
          100);
  REQUIRE((*last_converged)["drift_ppm"].get<double>() == Approx(23.0).margin(1.0));

  std::ifstream csv(dir / "x.csv");
  std::getline(csv, line);
  REQUIRE(line == "t1_ns,t2_ticks,t3_ticks,t4_ns");
  std::size_t rows = 0;
  std::int64_t t1 = 0, t4 = 0;
  std::uint64_t t2 = 0, t3 = 0;
  char comma = 0;
  while (std::getline(csv, line)) {
    std::istringstream row(line);
    row >> t1 >> comma >> t2 >> comma >> t3 >> comma >> t4;
    REQUIRE(t4 > t1);
    REQUIRE(t3 >= t2);
    ++rows;
  }
  REQUIRE(rows > 200);  // 2 Hz for 120 s, minus losses
  REQUIRE(static_cast<double>(t4) * 1e-9 <= seconds.back()["t_host_s"].get<double>() + 1.0);
  // t2 is in rig ticks (1 MHz): 12.5 s of offset plus the run.
  REQUIRE(t2 > 12500000);

  REQUIRE_THAT(run.out, Catch::Contains("converged") && Catch::Contains("drift=") && Catch::Contains("record:"));

  std::filesystem::path record_path;
  // The record's HTML report and CSV sit beside it; the record is the one .json file.
  for (const auto& entry : std::filesystem::directory_iterator(dir / "out")) {
    if (entry.path().extension() == ".json") {
      REQUIRE(record_path.empty());
      record_path = entry.path();
    }
  }
  REQUIRE(record_path.extension() == ".json");
  std::ifstream in(record_path);
  const auto record = nlohmann::json::parse(in);
  REQUIRE(record.at("procedure").at("name") == "clock_sync");
  REQUIRE(record.at("results").at("calibration").size() == 1);
  REQUIRE((record.at("outcome") == "pass") == (run.exit_code == 0));
  const auto& calibration = record.at("results").at("calibration").at(0);
  REQUIRE(calibration.at("quantity") == "oscillator_ppm");
  REQUIRE(calibration.at("value").get<double>() == Approx(23.0).margin(0.5));
  REQUIRE(record.at("raw").at("plots").size() == 2);
  REQUIRE(record.at("results").at("converged") == true);
  REQUIRE(record.at("results").at("error_bound_us").get<double>() > 0);
  REQUIRE(test::validate_record_json(record, "clock-sync") == 0);
}

TEST_CASE("timerig sync: a mistyped rig key exits 2 naming file, line and key") {
  const std::string bench = write_bench("cli-bad", "    drift_ppm: 3\n    link: {latency_us: 400, jiter_us: 5}\n");
  const auto run = test::run_timerig("sync --bench " + bench + " --duration 10s --out " +
                                     (test::scratch_dir("sync-cli-bad") / "out").string());
  REQUIRE(run.exit_code == 2);
  REQUIRE_THAT(run.err, Catch::Contains("cli-bad.yaml:7") && Catch::Contains("rig.mock.link.jiter_us"));
}

TEST_CASE("timerig sync: a run that never converged fails (exit 1) and its record says converged: false") {
  const auto dir = test::scratch_dir("sync-cli-never");
  // Five milliseconds of queueing each way: a 30 us sigma is out of reach in a few seconds.
  const std::string bench =
      write_bench("cli-never", "    drift_ppm: 3\n    link: {latency_us: 400, jitter_us: 5000}\n");
  const auto cli =
      test::run_timerig("--quiet sync --bench " + bench + " --duration 4s --out " + (dir / "out").string());
  REQUIRE(cli.exit_code == 1);
  std::filesystem::path record_path;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "out")) {
    if (entry.path().extension() == ".json") {
      record_path = entry.path();
    }
  }
  REQUIRE(!record_path.empty());
  std::ifstream in(record_path);
  const auto record = nlohmann::json::parse(in);
  REQUIRE(record.at("outcome") == "fail");
  REQUIRE(record.at("results").at("converged") == false);
  REQUIRE(record.at("results").at("convergence_time_s").is_null());
  const auto& measurements = record.at("measurements");
  const auto converged = std::find_if(measurements.begin(), measurements.end(),
                                      [](const nlohmann::json& m) { return m.at("name") == "converged"; });
  REQUIRE(converged != measurements.end());
  REQUIRE(converged->at("outcome") == "fail");
  REQUIRE(test::validate_record_json(record, "clock-sync-never") == 0);
}

TEST_CASE("behind a USB-UART bridge's 16 ms latency timer every converged second is within its error bound") {
  // The bridge holds each reply until its timer expires: up to 16 ms more on the way back, an
  // asymmetry no exchange can see. The one sigma excludes it (and the record says so); the error
  // bound holds anyway.
  const auto path = test::scratch_dir("sync-bridge") / "bench.yaml";
  std::ofstream(path) << "bench: bridge\nrig:\n  driver: sim\n  serial: SIM-BRIDGE\n  converge_us: 2000\n  mock:\n"
                      << acceptance_mock(-20.0, ", rx_latency_timer_ms: 16");
  for (const std::uint64_t seed : {4, 5}) {
    CAPTURE(seed);
    const auto r = run(path.string(), seed);
    const auto& s = r.summary;
    REQUIRE(s.band_checked > 400);
    CHECK(s.bound_violations == 0);
    std::size_t outside_3_sigma = 0;
    for (const auto& sec : r.seconds) {
      if (sec.converged) {
        REQUIRE(sec.error_bound_us.has_value());
        CHECK(std::abs(sec.offset_us - *sec.truth_offset_us) <= *sec.error_bound_us);
        outside_3_sigma += std::abs(sec.offset_us - *sec.truth_offset_us) > 3 * sec.uncertainty_us ? 1 : 0;
      }
    }
    // The one sigma does not speak to the bridge's asymmetry: it misses.
    CHECK(outside_3_sigma > 0);
    const auto record = r.record.to_json();
    CHECK(record.at("results").at("uncertainty_excludes_asymmetry") == true);
    CHECK(record.at("results").at("bound_violations") == 0);
    CHECK_THAT(record.at("notes").dump(), Catch::Contains("excludes the link asymmetry"));
  }
}
