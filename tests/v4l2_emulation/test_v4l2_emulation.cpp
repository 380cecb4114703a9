// The real V4L2 backend's ioctl path against the emulated capture device (this suite runs with
// libtimerig_v4l2_emulation.so preloaded): format, size, rate and exposure chosen and read back,
// single- and multi-planar, crops, restarts, dropped frames, refused formats, frames outliving the
// camera; and `timerig camera-latency` end to end through that backend, checked against the
// emulated sensor's ground truth.
//
// How the two clocks meet: nothing here is simulated time. The emulated camera runs its frame
// clock on CLOCK_MONOTONIC, and its LED is driven by the bench's rig — the real firmware core on
// a host-clock HAL behind a pseudo-terminal that the rig's serial driver opens in place of
// `rig.path`. camera-latency schedules its flashes through the rig protocol and the rig's clock
// sync (drifting 25 ppm), exactly as on a real bench; the HAL turns each compare it fires into an
// LED pulse at a host instant, the camera integrates those pulses over each row's exposure, and
// records when the application dequeued each frame. The procedure never sees that truth; this
// test compares its record with it.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "core/stats/latency_histogram.hpp"
#include "core/time/clock.hpp"
#include "drivers/camera/intensity_reader.hpp"
#include "drivers/camera/v4l2/v4l2_camera.hpp"
#include "tests/support/schema.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::drivers::camera;

namespace {

struct Emulated {
  std::filesystem::path dir;
  std::string video;
  std::string subdevice;
  std::string serial;
  std::string truth;
};

/// Writes an emulation file and points this process (and its children) at it.
Emulated emulate(const std::string& tag, const std::string& formats, const std::string& extra = "") {
  Emulated e;
  e.dir = test::scratch_dir("v4l2-emulation-" + tag);
  e.video = (e.dir / "video0").string();
  e.subdevice = (e.dir / "v4l-subdev0").string();
  e.serial = (e.dir / "ttyRIG0").string();
  e.truth = (e.dir / "truth.json").string();
  const auto path = e.dir / "emulation.yaml";
  std::ofstream(path) << fmt::format(R"(video: {}
subdevice: {}
serial: {}
formats: {}
truth: {}
seed: 5
sensor:
  width: 320
  height: 240
  fps: 60
  exposure_us: 4000
  shutter: rolling
  line_time_us: 30
  stamp: end_of_readout
  stamp_offset_us: 150
  pipeline:
    - {{name: usb, dist: normal, mean_ms: 3, sd_ms: 0.5}}
    - {{name: driver, dist: uniform, min_ms: 0.3, max_ms: 1.2}}
  noise: 2.0
  led_roi: {{x: 150, y: 0, width: 40, height: 240}}
  led_gain: 180
rig: {{drift_ppm: 25, led_channel: 0}}
{}
)",
                                     e.video, e.subdevice, e.serial, formats, e.truth, extra);
  setenv("TIMERIG_V4L2_EMULATION", path.c_str(), 1);
  return e;
}

V4l2Options options(const Emulated& e, std::optional<PixelFormat> format) {
  V4l2Options o;
  o.device = e.video;
  o.stream.pixel_format = format;
  o.stream.width = 320;
  o.stream.height = 240;
  o.stream.fps = 60;
  return o;
}

/// Frames until `count` arrived or 10 s passed. The first `keep` keep their buffers (pixels and
/// all); the others hand them back at once, as the device has only a few.
std::vector<Frame> collect(FrameSource& cam, std::size_t count, const HostClock& clock, std::size_t keep = 0) {
  std::vector<Frame> frames;
  const HostTime deadline = clock.now() + seconds(10);
  while (frames.size() < count && clock.now() < deadline) {
    cam.pump(milliseconds(50));
    for (auto& f : cam.take_frames()) {
      if (frames.size() >= keep) {
        f.owner.reset();
        f.data = nullptr;
      }
      frames.push_back(std::move(f));
    }
  }
  return frames;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("emulated V4L2: the bench's format, size, rate and exposure are set, read back and delivered") {
  const Emulated e = emulate("settings", "[MJPG, YUYV, GREY]");
  MonotonicHostClock clock;
  std::vector<Frame> frames;
  {
    auto o = options(e, PixelFormat::yuyv);
    o.stream.exposure = microseconds(2000);
    V4l2Camera cam(o, clock);
    const auto s = cam.settings();
    REQUIRE(s.has_value());
    CHECK(s->pixel_format == PixelFormat::yuyv);
    CHECK(s->device_format == "YUYV");
    CHECK(s->width == 320);
    CHECK(s->height == 240);
    CHECK(s->stride == 640);
    CHECK(s->fps == Approx(60.0));
    REQUIRE(s->exposure.has_value());
    CHECK(*s->exposure == microseconds(2000));
    CHECK(cam.model() == "timerig emulated camera");
    cam.start();
    frames = collect(cam, 30, clock, 2);
    cam.stop();
    REQUIRE(frames.size() >= 30);
    IntensityReader reader;
    for (const auto& f : frames) {
      CHECK(f.format == PixelFormat::yuyv);
      CHECK(f.stride == 640);
      CHECK(f.size == 640U * 240U);
      CHECK(f.stamp_meaning == StampMeaning::end_of_frame);
      REQUIRE(f.driver_stamp.has_value());
      CHECK(*f.driver_stamp < f.arrival);
      if (f.data != nullptr) {
        CHECK(cv::mean(reader.image(f))[0] == Approx(16.0).margin(1.0));  // dark: the black level
      }
    }
    CHECK(cam.counters().delivered == frames.size());
  }
  // The camera and then its frames are gone: the device node closed and wrote its truth.
  const auto stamps = [&] {
    std::map<std::uint64_t, std::int64_t> m;
    for (const auto& f : frames) {
      m[f.raw_id] = f.driver_stamp->ns();
    }
    return m;
  }();
  frames.clear();
  const auto truth = read_json(e.truth);
  std::size_t matched = 0;
  for (const auto& t : truth["frames"]) {
    const auto it = stamps.find(t["sequence"].get<std::uint64_t>());
    if (it != stamps.end()) {
      CHECK(t["exposure_ns"].get<std::int64_t>() == 2'000'000);
      CHECK(std::abs(it->second - t["stamp_ns"].get<std::int64_t>()) < 1000);  // timeval: us resolution
      ++matched;
    }
  }
  CHECK(matched == stamps.size());
}

TEST_CASE("emulated V4L2: stop and start twice, every stream delivering with frame ids that keep increasing") {
  const Emulated e = emulate("restart", "[YUYV]");
  MonotonicHostClock clock;
  {
    V4l2Camera cam(options(e, PixelFormat::yuyv), clock);
    std::vector<Frame> all;
    for (int stream = 0; stream < 3; ++stream) {
      cam.start();
      auto frames = collect(cam, 12, clock);
      cam.stop();
      INFO("stream " << stream);
      REQUIRE(frames.size() >= 12);
      CHECK(frames.front().raw_id < 3);  // the driver numbers every stream from 0
      all.insert(all.end(), frames.begin(), frames.end());
    }
    for (std::size_t i = 1; i < all.size(); ++i) {
      CHECK(all[i].id > all[i - 1].id);
    }
    CHECK(cam.counters().delivered == all.size());
  }
  CHECK(read_json(e.truth)["streams"] == 3);
}

TEST_CASE("emulated V4L2: frames the device counted but never delivered are counted as dropped") {
  const Emulated e = emulate("gaps", "[YUYV]", "drop_sequences: [5, 6, 12]");
  MonotonicHostClock clock;
  std::uint64_t dropped = 0;
  std::uint64_t last = 0;
  {
    V4l2Camera cam(options(e, PixelFormat::yuyv), clock);
    cam.start();
    const auto frames = collect(cam, 20, clock);
    cam.stop();
    REQUIRE(frames.size() >= 20);
    dropped = cam.counters().dropped;
    last = frames.back().raw_id;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      CHECK(frames[i].raw_id != 5);
      CHECK(frames[i].raw_id != 12);
    }
  }
  // Every sequence number up to the last frame that did not arrive: the three left out, and any
  // that found no free buffer on a loaded machine.
  std::uint64_t missing = 0;
  const auto truth = read_json(e.truth);
  for (const auto& t : truth["frames"]) {
    if (t["sequence"].get<std::uint64_t>() < last && t["fate"] != "delivered") {
      ++missing;
    }
  }
  CHECK(missing >= 3);
  CHECK(dropped == missing);
}

TEST_CASE("emulated V4L2: a format the device lacks, or one timerig cannot read, is refused naming both") {
  MonotonicHostClock clock;
  {
    const Emulated e = emulate("unreadable", "[RGB3]");
    CHECK_THROWS_WITH(V4l2Camera(options(e, std::nullopt), clock),
                      Catch::Contains("RGB3") && Catch::Contains("cannot read") && Catch::Contains("mjpeg"));
  }
  {
    const Emulated e = emulate("missing-format", "[YUYV, MJPG]");
    CHECK_THROWS_WITH(V4l2Camera(options(e, PixelFormat::bayer_rggb8), clock),
                      Catch::Contains("bayer_rggb8") && Catch::Contains("RGGB") && Catch::Contains("YUYV, MJPG") &&
                          Catch::Contains("yuyv, mjpeg"));
  }
}

TEST_CASE("emulated V4L2: a multi-planar device streams NV12M, read from its luma plane") {
  const Emulated e = emulate("mplane", "[NM12]", "multiplanar: true");
  MonotonicHostClock clock;
  V4l2Camera cam(options(e, PixelFormat::nv12), clock);
  CHECK(cam.settings()->device_format == "NM12");
  cam.start();
  const auto frames = collect(cam, 8, clock, 3);
  cam.stop();
  REQUIRE(frames.size() >= 8);
  IntensityReader reader;
  for (const auto& f : frames) {
    CHECK(f.format == PixelFormat::nv12);
    CHECK(f.size == 320U * 240U);  // plane 0 only: the luma
    if (f.data != nullptr) {
      CHECK(cv::mean(reader.image(f))[0] == Approx(16.0).margin(1.0));
    }
  }
}

TEST_CASE("emulated V4L2: a frame outlives its camera, its buffer mapped until the frame goes") {
  const Emulated e = emulate("outlive", "[GREY]");
  MonotonicHostClock clock;
  Frame kept;
  {
    V4l2Camera cam(options(e, PixelFormat::mono8), clock);
    cam.start();
    auto frames = collect(cam, 3, clock, 3);
    REQUIRE(frames.size() >= 3);
    kept = frames.back();
  }
  // The camera is gone; the frame's pixels are still readable (ASan would catch a read of an
  // unmapped buffer), and releasing it closes the device.
  IntensityReader reader;
  CHECK(cv::mean(reader.image(kept))[0] == Approx(16.0).margin(1.0));
  CHECK_FALSE(std::filesystem::exists(e.truth));
  kept = Frame{};
  CHECK(std::filesystem::exists(e.truth));
}

TEST_CASE("emulated V4L2: exposure on the sensor's subdevice, in lines of its line time") {
  const Emulated e = emulate("subdevice", "[RGGB]");
  MonotonicHostClock clock;
  {
    auto o = options(e, PixelFormat::bayer_rggb8);
    o.subdevice = e.subdevice;
    o.stream.exposure = microseconds(3000);
    V4l2Camera cam(o, clock);
    REQUIRE(cam.exposure().has_value());
    CHECK(to_microseconds(*cam.exposure()) == Approx(3000).margin(15));  // whole 30 us lines
    cam.start();
    CHECK(collect(cam, 3, clock).size() >= 3);
  }
  const auto truth = read_json(e.truth);
  for (const auto& t : truth["frames"]) {
    CHECK(t["exposure_ns"].get<double>() == Approx(3e6).margin(15e3));
  }
}

TEST_CASE("emulated V4L2: a crop (S_SELECTION, then S_FMT) sets width, height and stride") {
  const Emulated e = emulate("crop", "[YUYV]");
  MonotonicHostClock clock;
  V4l2Camera cam(options(e, PixelFormat::yuyv), clock);
  cam.set_roi({0, 0, 160, 120});
  CHECK(cam.settings()->width == 160);
  CHECK(cam.settings()->height == 120);
  CHECK(cam.settings()->stride == 320);
  cam.start();
  const auto frames = collect(cam, 3, clock);
  REQUIRE(frames.size() >= 3);
  CHECK(frames.back().width == 160);
  CHECK(frames.back().stride == 320);
}

namespace {

/// `timerig camera-latency` on the emulated bench; returns its record and the device's truth.
std::pair<nlohmann::json, nlohmann::json> run_cli(const std::string& tag, const std::string& format) {
  const Emulated e = emulate(tag, "[YUYV, MJPG]");
  const auto bench = e.dir / "bench.yaml";
  std::ofstream(bench) << fmt::format(R"(bench: emulated-v4l2
camera:
  driver: v4l2
  device: {}
  model: emulated-uvc
  buffers: 8
  pixel_format: {}
  width: 320
  height: 240
  fps: 60
  exposure_us: 4000
rig: {{driver: serial, path: {}, baud: 921600, converge_us: 400, lead_time_ms: 30}}
led: {{driver: rig, channel: 0}}
procedures:
  camera_latency: {{pulse_us: 200, flash_spacing_frames: 4, dark_frames: 8}}
)",
                                      e.video, format, e.serial);
  const auto out = e.dir / "out";
  const std::string command =
      fmt::format("'{}' --quiet camera-latency --bench '{}' --flashes 240 --out '{}' > '{}' 2>&1", TIMERIG_CLI,
                  bench.string(), out.string(), (e.dir / "cli.log").string());
  const int status = std::system(command.c_str());
  std::ifstream log(e.dir / "cli.log");
  const std::string output((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  INFO(output);
  REQUIRE(status == 0);
  std::string record_path;
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    if (entry.path().extension() == ".json" && entry.path().filename().string().rfind("camera_latency", 0) == 0) {
      record_path = entry.path().string();
    }
  }
  REQUIRE_FALSE(record_path.empty());
  if (std::getenv("TIMERIG_KEEP_EMULATION") != nullptr) {
    std::filesystem::copy(record_path, std::getenv("TIMERIG_KEEP_EMULATION"),
                          std::filesystem::copy_options::overwrite_existing);
  }
  return {read_json(record_path), read_json(e.truth)};
}

void check_against_truth(const nlohmann::json& record, const nlohmann::json& truth, const std::string& format) {
  const auto& r = record["results"];
  INFO(r.dump(1));
  REQUIRE(record["outcome"] == "characterized");  // no limits to judge a camera against
  CHECK(test::validate_record_json(record, "v4l2-" + format) == 0);
  CHECK(record["backends"]["camera"] == "v4l2");
  // What the device was set to, read back from it.
  const auto& settings = record["device_settings"]["camera"];
  CHECK(settings["pixel_format"] == format);
  CHECK(settings["device_format"] == (format == "yuyv" ? "YUYV" : "MJPG"));
  CHECK(settings["width"] == 320);
  CHECK(settings["height"] == 240);
  CHECK(settings["fps"] == 60.0);
  CHECK(settings["exposure_us"] == 4000.0);
  CHECK(r["shutter"] == "rolling");
  CHECK(r["stamp_meaning"] == "end_of_frame");
  std::vector<double> ages_us;
  double stamp_to_measure_us = 0;
  double exposure_us = 0;
  for (const auto& t : truth["frames"]) {
    stamp_to_measure_us = (t["measure_ns"].get<double>() - t["stamp_ns"].get<double>()) * 1e-3;
    exposure_us = t["exposure_ns"].get<double>() * 1e-3;
    if (t["dequeued_ns"].get<std::int64_t>() > 0) {
      ages_us.push_back((t["dequeued_ns"].get<double>() - t["measure_ns"].get<double>()) * 1e-3);
    }
  }
  REQUIRE(ages_us.size() > 500);
  std::sort(ages_us.begin(), ages_us.end());
  const double p50 = stats::sample_quantile(ages_us, 0.5);
  const double p99 = stats::sample_quantile(ages_us, 0.99);
  const double line_time_us = truth["line_time_us"].get<double>();
  // The flashes' times come through the rig's clock sync over a real-time link: each estimate must
  // lie within the mock benches' limit (50 us, 2 % of the line time) or within 4 sigma of the
  // uncertainty the record reports, whichever is wider. (On a host loaded far beyond its cores the
  // sync's own error grows past both: the record's uncertainty leaves it out.)
  INFO("truth: exposure " << exposure_us << " us, stamp->measure " << stamp_to_measure_us << " us, line time "
                          << line_time_us << " us, arrival p50 " << p50 << " p99 " << p99 << " us");
  const auto within = [](const nlohmann::json& v, double expected, double floor) {
    return std::abs(v["value"].get<double>() - expected) < std::max(floor, 4.0 * v["uncertainty_us"].get<double>());
  };
  CHECK(within(r["exposure_us"], exposure_us, 50.0));
  CHECK(within(r["stamp_to_measure_us"], stamp_to_measure_us, 50.0));
  CHECK(within(r["line_time_us"], line_time_us, 0.02 * line_time_us));
  // The arrival quantiles inherit the stamp offset's error (t_measure is the stamp plus it): each
  // within 2 % (p50) or 5 % (p99) of the truth, or within 4 sigma of its published uncertainty.
  const auto quantile_within = [&](const std::string& quantity, double expected, double floor) {
    for (const auto& c : r["calibration"]) {
      if (c["quantity"] == quantity) {
        INFO(quantity << " " << c.dump());
        return std::abs(c["value"].get<double>() - expected) < std::max(floor, 4.0 * c.value("uncertainty", 0.0));
      }
    }
    FAIL("no calibration value " << quantity);
    return false;
  };
  CHECK(quantile_within("measure_to_arrival_p50_us", p50, 0.02 * p50));
  CHECK(quantile_within("measure_to_arrival_p99_us", p99, 0.05 * p99));
}

}  // namespace

TEST_CASE("timerig camera-latency through the V4L2 backend on the emulated device: yuyv, against its truth") {
  const auto [record, truth] = run_cli("cli-yuyv", "yuyv");
  CHECK(record["results"]["frames"]["received"].get<int>() > 500);
  check_against_truth(record, truth, "yuyv");
}

TEST_CASE("timerig camera-latency through the V4L2 backend on the emulated device: mjpeg, against its truth") {
  const auto [record, truth] = run_cli("cli-mjpeg", "mjpeg");
  check_against_truth(record, truth, "mjpeg");
}
