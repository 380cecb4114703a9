// The LED-flash procedure against mock cameras whose truth it never sees.

#include <catch2/catch.hpp>

#include <algorithm>

#include "core/sim/rng.hpp"
#include "core/stats/latency_histogram.hpp"
#include "drivers/camera/camera_factory.hpp"
#include "drivers/camera/mock/mock_camera.hpp"
#include "drivers/led/led_factory.hpp"
#include "procedures/camera_latency/camera_latency.hpp"
#include "procedures/camera_latency/led_output.hpp"
#include "tests/support/camera_bench.hpp"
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

Outcome run_case(const std::string& tag, const test::MockCameraSpec& spec, int flashes = 500) {
  SessionOptions so;
  so.bench_path = test::write_camera_bench(tag, spec);
  so.quiet = true;
  Session session(so);
  auto camera = drivers::camera::make_frame_source(session.bench(), session.runtime());
  auto led = drivers::make_led_output(session.bench().device("led"), session.runtime());
  const auto& mock = dynamic_cast<MockCamera&>(*camera);
  const auto record = cl::run(session, *camera, *led, cl::options_from_bench(session.bench(), flashes));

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

void check_against_truth(const Outcome& o, bool rolling) {
  const auto& r = o.record["results"];
  INFO(r.dump(1));
  REQUIRE(o.record["outcome"] == "pass");
  CHECK(r["shutter"] == (rolling ? "rolling" : "global"));
  CHECK(std::abs(r["exposure_us"]["value"].get<double>() - o.truth_exposure_us) < 50.0);
  CHECK(std::abs(r["stamp_to_measure_us"]["value"].get<double>() - o.truth_stamp_to_measure_us) < 50.0);
  const double line_time = r["line_time_us"]["value"].get<double>();
  if (rolling) {
    CHECK(std::abs(line_time - o.truth_line_time_us) < 0.02 * o.truth_line_time_us);
  } else {
    CHECK(std::abs(line_time) < 0.5);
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
  auto a = run_case("rerun", spec, 120).record;
  auto b = run_case("rerun", spec, 120).record;
  CHECK(a["record_id"] != b["record_id"]);
  CHECK(test::validate_record_json(a, "camera-latency") == 0);
  a.erase("record_id");
  b.erase("record_id");
  // Each run writes its bench into its own scratch folder.
  CHECK(a["bench"]["file"] != b["bench"]["file"]);
  a["bench"].erase("file");
  b["bench"].erase("file");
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
  auto camera = drivers::camera::make_frame_source(session.bench(), session.runtime());
  auto led = drivers::make_led_output(session.bench().device("led"), session.runtime());
  StuckLed stuck(*led);
  const auto r = cl::run(session, *camera, stuck, cl::options_from_bench(session.bench(), 60)).to_json();
  CHECK(r["outcome"] == "error");
  CHECK_THAT(r["error"].get<std::string>(), Catch::Contains("every frame"));
}

TEST_CASE("camera-latency through the sim rig's LED output on the demo bench") {
  SessionOptions so;
  so.bench_path = test::source_path("fixtures/benches/mock.yaml");
  so.quiet = true;
  Session session(so);
  auto camera = drivers::camera::make_frame_source(session.bench(), session.runtime());
  const auto& mock = dynamic_cast<MockCamera&>(*camera);
  auto led = cl::open_led(session);  // opens the sim rig and waits for its clock sync
  const auto r = cl::run(session, *camera, *led, cl::options_from_bench(session.bench(), 150)).to_json();
  INFO(r.dump(1));
  REQUIRE(r["outcome"] == "pass");
  CHECK(r["results"]["shutter"] == "rolling");
  CHECK(std::abs(r["results"]["stamp_to_measure_us"]["value"].get<double>() -
                 to_microseconds(mock.truth_stamp_to_measure())) < 50.0);
  CHECK(std::abs(r["results"]["exposure_us"]["value"].get<double>() - to_microseconds(mock.truth_params().exposure)) <
        50.0);
}
