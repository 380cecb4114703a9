// The LED-flash procedure against mock cameras whose truth it never sees.

#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "core/sim/rng.hpp"
#include "core/stats/latency_histogram.hpp"
#include "drivers/camera/mock/mock_camera.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "tests/support/camera_bench.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/sanitized_build.hpp"
#include "tests/support/schema.hpp"

using namespace timerig;
namespace cl = timerig::procedures::camera_latency;
using drivers::camera::MockCamera;

namespace {

struct Outcome {
  nlohmann::json record;
  double truth_exposure_us;
  double truth_line_time_us;
  double truth_stamp_to_measure_us;
  double truth_p50_us;
  double truth_p99_us;
};

Outcome run_bench(const std::string& bench_path, int flashes) {
  SessionOptions so;
  so.bench_path = bench_path;
  so.quiet = true;
  Session session(so);
  const auto& mock = dynamic_cast<MockCamera&>(session.camera());
  const auto record = cl::run(session, cl::options_from_bench(session.bench(), flashes));

  // The truth of t_measure -> arrival: a fixed part plus the summed stages, by a large Monte Carlo
  // on a stream the camera never draws from.
  sim::Rng rng(987654321);
  std::vector<double> truth;
  const double fixed_us = to_microseconds(mock.truth_measure_to_readout_end());
  for (int i = 0; i < 400000; ++i) {
    Duration sum{0};
    for (const auto& stage : mock.truth_params().pipeline) {
      sum += stage.latency->sample(rng);
    }
    truth.push_back(fixed_us + to_microseconds(sum));
  }
  std::sort(truth.begin(), truth.end());
  return {record.to_json(),
          to_microseconds(mock.truth_params().exposure),
          to_microseconds(mock.truth_params().line_time),
          to_microseconds(mock.truth_stamp_to_measure()),
          stats::sample_quantile(truth, 0.5),
          stats::sample_quantile(truth, 0.99)};
}

Outcome run_case(const std::string& tag, const test::MockCameraSpec& spec, int flashes = 500) {
  return run_bench(test::write_camera_bench(tag, spec), flashes);
}

void check_against_truth(const Outcome& o, bool rolling) {
  const auto& r = o.record["results"];
  INFO(r.dump(1));
  // Nothing in a camera's characterization has limits: it is characterized, not passed.
  REQUIRE(o.record["outcome"] == "characterized");
  CHECK(r["shutter"] == (rolling ? "rolling" : "global"));
  CHECK(std::abs(r["exposure_us"]["value"].get<double>() - o.truth_exposure_us) < 50.0);
  CHECK(std::abs(r["stamp_to_measure_us"]["value"].get<double>() - o.truth_stamp_to_measure_us) < 50.0);
  if (rolling) {
    const double line_time = r["line_time_us"]["value"].get<double>();
    CHECK(std::abs(line_time - o.truth_line_time_us) < 0.02 * o.truth_line_time_us);
  } else {
    // Every row of a global shutter exposes together: there is no line time to publish.
    CHECK(r["line_time_us"]["value"].is_null());
    CHECK(r["line_time_us"]["uncertainty_us"].is_null());
    CHECK_THAT(r["line_time_us"]["reason"].get<std::string>(), Catch::Contains("global shutter"));
    for (const auto& c : r["calibration"]) {
      CHECK(c["quantity"] != "line_time_us");
    }
  }
  const auto& arrival = r["measure_to_arrival_us"];
  CHECK(std::abs(arrival["p50"].get<double>() - o.truth_p50_us) < 0.02 * o.truth_p50_us);
  CHECK(std::abs(arrival["p99"].get<double>() - o.truth_p99_us) < 0.05 * o.truth_p99_us);
  // Each reported uncertainty is honest: the truth lies within a few sigma of the estimate.
  CHECK(std::abs(r["stamp_to_measure_us"]["value"].get<double>() - o.truth_stamp_to_measure_us) <
        4.0 * r["stamp_to_measure_us"]["uncertainty_us"].get<double>() + 1.0);
  CHECK(r["frames"]["dropped"].get<int>() > 0);  // drop_prob 0.002 over ~2000 frames
  CHECK(r["frames"]["duplicated"] == 0);
}

const char* kTwoStages = R"(
      - {name: dma, dist: fixed, value_us: 700}
      - {name: driver, dist: normal, mean_ms: 3, sd_ms: 0.6})";

}  // namespace

TEST_CASE("camera-latency: rolling shutter, stamp at end of readout, three stages") {
  test::MockCameraSpec spec;
  check_against_truth(run_case("rolling-end", spec), true);
}

TEST_CASE("camera-latency: rolling shutter, stamp at start of exposure, two stages") {
  test::MockCameraSpec spec;
  spec.stamp = "start_of_exposure";
  spec.stamp_offset_us = -80;
  spec.line_time_us = 18;
  spec.exposure_us = 2500;
  spec.pipeline = kTwoStages;
  check_against_truth(run_case("rolling-start", spec), true);
}

TEST_CASE("camera-latency: global shutter, stamp at start of exposure, three stages") {
  test::MockCameraSpec spec;
  spec.shutter = "global";
  spec.line_time_us = 0;
  spec.stamp = "start_of_exposure";
  spec.stamp_offset_us = 40;
  check_against_truth(run_case("global-start", spec), false);
}

TEST_CASE("camera-latency: global shutter, stamp at end of readout, two stages") {
  test::MockCameraSpec spec;
  spec.shutter = "global";
  spec.line_time_us = 0;
  spec.exposure_us = 8000;
  spec.pipeline = kTwoStages;
  check_against_truth(run_case("global-end", spec), false);
}

// The same camera delivering each of the formats bench cameras come with: the detector reads each
// through its intensity view (luma bytes, Bayer green sites, RAW10, a region JPEG decode) and must
// meet the same limits as mono8.
namespace {
test::MockCameraSpec rolling_in(const std::string& format) {
  test::MockCameraSpec spec;
  spec.pixel_format = format;
  check_against_truth(run_case(format, spec), true);
  return spec;
}
}  // namespace

TEST_CASE("camera-latency: a yuyv camera meets the mono8 accuracy") { rolling_in("yuyv"); }

TEST_CASE("camera-latency: an mjpeg camera meets the mono8 accuracy") { rolling_in("mjpeg"); }

// Restart markers every 2 MCUs: the detector decodes only the intervals over the LED strip.
TEST_CASE("camera-latency: an mjpeg camera with restart markers meets the mono8 accuracy") {
  test::MockCameraSpec spec;
  spec.pixel_format = "mjpeg";
  spec.jpeg_restart_interval = 2;
  check_against_truth(run_case("mjpeg-restart", spec), true);
}

TEST_CASE("camera-latency: a bayer_rggb8 camera meets the mono8 accuracy") { rolling_in("bayer_rggb8"); }

TEST_CASE("camera-latency: a bayer_rggb10p camera meets the mono8 accuracy, global shutter too") {
  test::MockCameraSpec spec = rolling_in("bayer_rggb10p");
  spec.shutter = "global";
  spec.line_time_us = 0;
  spec.stamp = "start_of_exposure";
  spec.stamp_offset_us = 40;
  check_against_truth(run_case("bayer10p-global", spec), false);
}

TEST_CASE("camera-latency: reruns under one seed give identical records that follow the schema") {
  test::MockCameraSpec spec;
  const std::string bench = test::write_camera_bench("rerun", spec);
  auto a = run_bench(bench, 120).record;
  auto b = run_bench(bench, 120).record;
  CHECK(a["record_id"] != b["record_id"]);
  CHECK(test::validate_record_json(a, "camera-latency") == 0);
  a.erase("record_id");
  b.erase("record_id");
  CHECK(a == b);
}

TEST_CASE("camera-latency: fails clearly when the LED is never seen") {
  test::MockCameraSpec spec;
  spec.led_gain = 0;
  const auto r = run_case("never-seen", spec, 50).record;
  CHECK(r["outcome"] == "error");
  CHECK_THAT(r["error"].get<std::string>(), Catch::Contains("never seen"));
}

TEST_CASE("camera-latency: fails clearly when the LED saturates the sensor") {
  test::MockCameraSpec spec;
  spec.led_gain = 3000;  // 200 us flash -> 600 DN
  const auto r = run_case("saturated", spec, 60).record;
  CHECK(r["outcome"] == "error");
  CHECK_THAT(r["error"].get<std::string>(), Catch::Contains("saturates"));
}

namespace {
/// An LED whose driver never switches it off again: each pulse is stretched to ten seconds.
class StuckLed final : public drivers::PulseOutput {
 public:
  explicit StuckLed(drivers::PulseOutput& inner) : inner_(inner) {}
  [[nodiscard]] std::string name() const override { return "stuck"; }
  std::uint32_t schedule(HostTime at, Duration /*width*/) override { return inner_.schedule(at, seconds(10)); }
  std::vector<drivers::FiredPulse> take_fired() override { return inner_.take_fired(); }
  [[nodiscard]] Duration lead_time() const override { return inner_.lead_time(); }

 private:
  drivers::PulseOutput& inner_;
};
}  // namespace

TEST_CASE("camera-latency: fails clearly when the LED is seen in every frame") {
  test::MockCameraSpec spec;
  spec.led_gain = 20;
  SessionOptions so;
  so.bench_path = test::write_camera_bench("stuck", spec);
  so.quiet = true;
  Session session(so);
  StuckLed stuck(session.led());
  const auto r = cl::run(session, session.camera(), stuck, cl::options_from_bench(session.bench(), 60)).to_json();
  CHECK(r["outcome"] == "error");
  CHECK_THAT(r["error"].get<std::string>(), Catch::Contains("every frame"));
}

namespace {
/// The demo bench, its camera made a global shutter when asked.
std::string demo_bench(bool global) {
  const std::string demo = test::source_path("fixtures/benches/mock.yaml");
  if (!global) {
    return demo;
  }
  std::ifstream in(demo);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto swap = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  };
  swap("shutter: rolling", "shutter: global");
  swap("line_time_us: 20", "line_time_us: 0");
  swap("exposure_us: 4000", "exposure_us: 2700");
  const auto path = test::scratch_dir("camera-demo-global") / "bench.yaml";
  std::ofstream(path) << text;
  return path.string();
}
}  // namespace

TEST_CASE("camera-latency through the sim rig's LED output: the sync error every flash shares is in the sigmas") {
  // The rig fires the LED through its clock sync, whose error wanders slowly: every flash of a
  // run carries nearly the same error, which their scatter cannot show and averaging cannot
  // remove. Without it the stamp offset claimed ~1 us against errors of 5-25 us.
  for (const bool global : {false, true}) {
    for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(test::seeds_for_build(3, 1)); ++seed) {
      SessionOptions so;
      so.bench_path = demo_bench(global);
      so.seed = seed;
      so.quiet = true;
      Session session(so);
      const auto& mock = dynamic_cast<MockCamera&>(session.camera());
      // The LED is the sim rig's output: the session opens the rig and waits for its clock sync.
      const auto r = cl::run(session, cl::options_from_bench(session.bench(), 150)).to_json();
      INFO((global ? "global" : "rolling") << " seed " << seed << "\n" << r["results"].dump(1));
      REQUIRE(r["outcome"] == "characterized");
      const auto& res = r["results"];
      CHECK(res["shutter"] == (global ? "global" : "rolling"));
      const double shared = res["led_shared_uncertainty_us"].get<double>();
      CHECK(shared > 1.0);  // the rig's sync sigma, several us on this link
      const auto& s2m = res["stamp_to_measure_us"];
      CHECK(s2m["uncertainty_us"].get<double>() >= shared);
      CHECK(std::abs(s2m["value"].get<double>() - to_microseconds(mock.truth_stamp_to_measure())) <
            3.0 * s2m["uncertainty_us"].get<double>());
      const auto& exposure = res["exposure_us"];
      CHECK(std::abs(exposure["value"].get<double>() - to_microseconds(mock.truth_params().exposure)) <
            3.0 * exposure["uncertainty_us"].get<double>() + 1.0);
    }
  }
}

TEST_CASE("camera-latency: a quantile the sample cannot bound from above is published unbounded on that side") {
  // ~600 frames: p99.9's upper 95 % order statistic would rank past the last frame.
  test::MockCameraSpec spec;
  const auto o = run_case("p999", spec, 150);
  const auto& arrival = o.record["results"]["measure_to_arrival_us"];
  INFO(arrival.dump(1));
  REQUIRE(o.record["outcome"] == "characterized");
  CHECK(arrival["n"].get<int>() < 3000);
  CHECK(arrival["uncertainty_us"]["p999"].is_null());
  CHECK(arrival["ci95_us"]["p999"][1].is_null());
  CHECK(arrival["ci95_us"]["p999"][0].get<double>() <= arrival["p999"].get<double>());
  CHECK_THAT(arrival["unbounded"]["p999"].get<std::string>(), Catch::Contains("from above"));
  // p50 and p99 are bounded on both sides, and their interval holds the quantile.
  for (const char* key : {"p50", "p99"}) {
    CHECK(arrival["ci95_us"][key][0].get<double>() <= arrival[key].get<double>());
    CHECK(arrival["ci95_us"][key][1].get<double>() >= arrival[key].get<double>());
    CHECK(arrival["uncertainty_us"][key].get<double>() > 0);
  }
  for (const auto& c : o.record["results"]["calibration"]) {
    if (c["quantity"] == "measure_to_arrival_p999_us") {
      CHECK_FALSE(c.contains("uncertainty"));
      CHECK_FALSE(c.contains("ci95_high"));
      CHECK(c.contains("ci95_low"));
    }
  }
  CHECK(test::validate_record_json(o.record, "camera-latency-p999") == 0);
}
