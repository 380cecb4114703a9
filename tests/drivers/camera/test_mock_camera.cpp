// The mock camera's truth model, the frame-id unwrapper and the LED detector's pieces.

#include <catch2/catch.hpp>

#include <opencv2/core.hpp>

#include "core/config/config_error.hpp"
#include "core/errors.hpp"
#include "core/runtime/runtime.hpp"
#include "core/sim/wiring.hpp"
#include "drivers/camera/frame_id_unwrapper.hpp"
#include "drivers/camera/intensity_reader.hpp"
#include "drivers/camera/mock/mock_camera.hpp"
#include "drivers/output/mock/mock_pulse_output.hpp"
#include "drivers/output/pulse_wire.hpp"
#include "procedures/camera_latency/led_detector.hpp"
#include "session/session.hpp"
#include "tests/support/camera_bench.hpp"

using namespace timerig;
using namespace timerig::drivers::camera;
namespace cl = timerig::procedures::camera_latency;

TEST_CASE("frame ids extend across the 16-bit GigE wrap (65535 -> 1) and show gaps and repeats") {
  FrameIdUnwrapper ids(1, 65535);
  CHECK(ids.extend(65533) == 65532);
  CHECK(ids.extend(65535) == 65534);  // 65534 dropped: a gap of one
  CHECK(ids.extend(1) == 65535);      // wrapped
  CHECK(ids.extend(2) == 65536);
  CHECK(ids.extend(2) == 65536);      // a repeat maps onto the same id
  CHECK(ids.extend(65535) == 65534);  // a late frame from before the wrap stays before it
  CHECK(ids.extend(3) == 65537);
}

TEST_CASE("a mock rolling-shutter frame lights exactly the rows that were exposing during a pulse") {
  test::MockCameraSpec spec;
  spec.drop_prob = 0;
  SessionOptions so;
  so.bench_path = test::write_camera_bench("rows", spec);
  so.quiet = true;
  Session session(so);
  auto& cam = dynamic_cast<MockCamera&>(session.camera());
  auto& world = *session.world();
  cam.start();
  world.scheduler().run_until(SimTime::from_ns(200000000));
  const auto first = cam.truth_frames().back();
  // A 100 us pulse 5 ms after the start of a later frame: rows r with r*30us <= 5ms <= r*30us + 4ms.
  const SimTime frame_start = first.start_of_exposure + from_seconds(3.0 / 30.0);
  drivers::MockPulseOutput led(world, drivers::kMockLedLine, Duration{0});
  led.schedule(sim::to_host(frame_start + microseconds(5000)), microseconds(100));
  world.scheduler().run_until(frame_start + milliseconds(60));
  const auto frames = cam.take_frames();
  const Frame* lit = nullptr;
  for (const auto& f : frames) {
    for (const auto& t : cam.truth_frames()) {
      if (t.id == f.id && std::abs((t.start_of_exposure - frame_start).count()) < 1000000) {
        lit = &f;
      }
    }
  }
  REQUIRE(lit != nullptr);
  std::vector<float> profile;
  drivers::camera::IntensityReader reader;
  reader.row_profile(*lit, cv::Rect(150, 0, 40, 240), profile);
  // Row r exposes over [30r, 30r + 4000] us and the pulse is [5000, 5100]: rows 37..166 hold all of
  // it (100 us * 0.18 DN/us = 18 DN over the black level of 16), rows 36 and 167 a part.
  CHECK(profile[100] == Approx(16 + 18).margin(1.5));
  CHECK(profile[37] == Approx(16 + 18).margin(1.5));
  CHECK(profile[166] == Approx(16 + 18).margin(1.5));
  CHECK(profile[36] == Approx(16 + 18 * 0.8).margin(1.5));   // [1080, 5080]: 80 us of the pulse
  CHECK(profile[167] == Approx(16 + 18 * 0.9).margin(1.5));  // [5010, 9010]: 90 us
  CHECK(profile[20] == Approx(16).margin(1.5));
  CHECK(profile[200] == Approx(16).margin(1.5));
  // Stamps follow the truth model: end of readout + 150 us, on the host clock.
  const auto& truth = cam.truth_frames()[lit->id];
  CHECK(lit->driver_stamp->ns() == truth.end_of_readout.ns() + 150000);
  CHECK(lit->arrival.ns() == truth.arrival.ns());
  CHECK(lit->camera_stamp.has_value());
}

TEST_CASE("in line-trigger mode a rising edge of the bench's trigger output starts an exposure") {
  test::MockCameraSpec spec;
  spec.drop_prob = 0;
  spec.extra = "trigger: {driver: mock}";
  SessionOptions so;
  so.bench_path = test::write_camera_bench("trigger", spec);
  so.quiet = true;
  Session session(so);
  auto& cam = dynamic_cast<MockCamera&>(session.camera());
  auto& world = *session.world();
  cam.set_trigger_mode(TriggerMode::line);
  cam.start();
  auto& line = world.line("trigger.mock");
  const SimTime edge = SimTime::from_ns(123456789);
  world.scheduler().schedule_at(edge, [&] { line.set(edge, 1.0); });
  world.scheduler().schedule_at(edge + microseconds(10), [&] { line.set(edge + microseconds(10), 0.0); });
  world.scheduler().run_until(SimTime::from_ns(500000000));
  REQUIRE(cam.truth_frames().size() == 1);
  CHECK(cam.truth_frames()[0].start_of_exposure == edge);
  CHECK(cam.take_frames().size() == 1);
}

TEST_CASE("mock camera keys are checked with file, line and key") {
  test::MockCameraSpec spec;
  spec.shutter = "sideways";
  SessionOptions so;
  so.bench_path = test::write_camera_bench("bad", spec);
  // The camera's keys are checked when the session starts, before anything is opened.
  CHECK_THROWS_WITH(Session(so),
                    Catch::Contains("camera.mock.shutter") && Catch::Contains("sideways") && Catch::Contains(".yaml:"));
}

TEST_CASE("the LED is located from a flash/no-flash difference and bands are found with hysteresis") {
  cv::Mat dark(120, 160, CV_8U, cv::Scalar(16));
  cv::Mat lit = dark.clone();
  lit(cv::Rect(40, 10, 32, 100)).setTo(120);
  lit.at<std::uint8_t>(5, 150) = 200;  // a hot pixel: smaller than the LED's region
  const auto where = cl::locate_led(dark, lit, 12.0);
  REQUIRE(where);
  CHECK(where->roi.y == 10);
  CHECK(where->roi.height == 100);
  CHECK(where->roi.x >= 40);
  CHECK(where->roi.x + where->roi.width <= 72);
  CHECK_FALSE(cl::locate_led(dark, dark, 12.0));

  std::vector<float> profile(50, 0.0F);
  for (int r = 10; r < 30; ++r) {
    profile[static_cast<std::size_t>(r)] = 20.0F;
  }
  profile[9] = 2.0F;   // a partial row above `low` joins the band
  profile[40] = 2.0F;  // a noise bump above `low` but never above `high` starts nothing
  const auto band = cl::find_band(profile, 8.0, 1.0, 0);
  REQUIRE(band);
  CHECK(band->first == 9);
  CHECK(band->last == 29);
  CHECK(band->plateau == Approx(20.0));
  CHECK(band->sum == Approx(20.0 * 20 + 2.0));
  CHECK_FALSE(cl::find_band(std::vector<float>(50, 0.5F), 8.0, 1.0));
}

TEST_CASE("mock camera controls: software trigger, exposure, ROI crop (zero-copy view of the sensor)") {
  test::MockCameraSpec spec;
  spec.drop_prob = 0;
  SessionOptions so;
  so.bench_path = test::write_camera_bench("controls", spec);
  so.quiet = true;
  Session session(so);
  auto& cam = dynamic_cast<MockCamera&>(session.camera());
  auto& world = *session.world();
  cam.set_trigger_mode(TriggerMode::software);
  cam.set_exposure(microseconds(1000));
  cam.set_roi({10, 20, 64, 32});
  CHECK_THROWS_AS(cam.set_roi({300, 0, 64, 32}), DeviceError);
  CHECK_THROWS_AS(cam.set_exposure(milliseconds(40)), DeviceError);  // longer than the 33 ms frame period
  cam.start();
  world.scheduler().run_until(SimTime::from_ns(100000000));
  CHECK(cam.truth_frames().empty());  // no trigger, no exposure
  cam.software_trigger();
  const SimTime triggered = world.now();
  world.scheduler().run_until(SimTime::from_ns(300000000));
  REQUIRE(cam.truth_frames().size() == 1);
  const auto& truth = cam.truth_frames()[0];
  CHECK(truth.start_of_exposure == triggered);
  CHECK(truth.end_of_readout - truth.start_of_exposure == microseconds(30 * 239 + 1000));
  const auto frames = cam.take_frames();
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].width == 64);
  CHECK(frames[0].height == 32);
  CHECK(frames[0].stride == 64);  // the region's own rows
  CHECK(frames[0].exposure == microseconds(1000));
  drivers::camera::IntensityReader reader;
  CHECK(cv::mean(reader.image(frames[0]))[0] == Approx(16).margin(1));
}
