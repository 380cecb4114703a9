// The Aravis backend for real: Aravis's fake GigE Vision camera serving the real protocol on
// loopback (one per network namespace: the ctest entries hold a RESOURCE_LOCK), also with software
// trigger, and the in-process Fake interface (which free-runs whatever its trigger mode).

#include <catch2/catch.hpp>

#include <arv.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/time/clock.hpp"
#include "drivers/camera/aravis/aravis_camera.hpp"
#include "drivers/camera/intensity_reader.hpp"
#include "drivers/camera/intensity_view.hpp"
#include "tests/support/aravis_gv_fake.hpp"

using namespace timerig;
using namespace timerig::drivers::camera;

namespace {
std::vector<Frame> collect(AravisCamera& cam, std::size_t count, Duration timeout, const HostClock& clock) {
  std::vector<Frame> frames;
  const HostTime deadline = clock.now() + timeout;
  while (frames.size() < count && clock.now() < deadline) {
    cam.pump(milliseconds(100));
    for (auto& f : cam.take_frames()) {
      // Keep only the metadata: the buffers go back to the stream as the copies are dropped.
      f.owner.reset();
      f.data = nullptr;
      frames.push_back(std::move(f));
    }
  }
  return frames;
}
}  // namespace

TEST_CASE("aravis: 120 frames from the fake GigE Vision camera on loopback, ids and stamps checked") {
  test::AravisGvFake fake("TIMERIG01");
  MonotonicHostClock clock;
  {
    AravisCamera cam(test::AravisGvFake::address(), "", 16, clock);
    CHECK(cam.model() == "Fake");
    cam.set_frame_rate(100.0);
    cam.set_exposure(microseconds(2000));
    REQUIRE(cam.exposure().has_value());
    CHECK(to_microseconds(*cam.exposure()) == Approx(2000).margin(1));
    cam.start();
    const auto frames = collect(cam, 120, seconds(15), clock);
    cam.stop();
    REQUIRE(frames.size() >= 120);
    std::size_t gaps = 0;
    bool wrapped = false;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const auto& a = frames[i - 1];
      const auto& b = frames[i];
      CHECK(b.id > a.id);  // extended ids keep increasing through the 16-bit wrap
      gaps += b.id - a.id - 1;
      wrapped = wrapped || b.raw_id < a.raw_id;
      REQUIRE(b.camera_stamp.has_value());
      REQUIRE(a.camera_stamp.has_value());
      CHECK(*b.camera_stamp > *a.camera_stamp);
      CHECK(b.arrival >= a.arrival);
    }
    CHECK(gaps <= frames.size() / 50);
    // The camera clock advances at least one frame period (10 ms) per id (the fake's thread sleeps
    // a period after each frame, so a loaded machine stretches it), and the host's system stamps
    // see the same mean period as the camera's own clock.
    const double ids = static_cast<double>(frames.back().id - frames.front().id);
    const double camera_ms = to_milliseconds(*frames.back().camera_stamp - *frames.front().camera_stamp) / ids;
    const double host_ms = to_milliseconds(*frames.back().driver_stamp - *frames.front().driver_stamp) / ids;
    CHECK(camera_ms >= 9.9);
    CHECK(camera_ms < 20.0);
    // Host stamps are arrival stamps: a loaded host delays single frames by tens of ms, so compare
    // the mean period loosely; the camera stamps above carry the exact check.
    CHECK(host_ms == Approx(camera_ms).epsilon(0.10));
    INFO("first raw id " << frames.front().raw_id);
    CHECK((wrapped || frames.front().raw_id + frames.size() < 65535));
    for (const auto& f : frames) {
      CHECK(f.width == 512);
      CHECK(f.height == 512);
      CHECK(f.format == PixelFormat::mono8);
      CHECK_FALSE(f.incomplete);
      REQUIRE(f.driver_stamp.has_value());
      // The system stamp (first packet in) precedes our pop, by less than a frame's worth of slack.
      CHECK(*f.driver_stamp <= f.arrival + milliseconds(1));
      CHECK(f.arrival - *f.driver_stamp < milliseconds(500));
    }
    CHECK(cam.counters().delivered == frames.size());
  }
}

TEST_CASE("aravis: the fake GigE Vision camera exposes once per software trigger, zero-copy") {
  // The GigE fake honours TriggerMode (the in-process "Fake" interface free-runs whatever it is
  // set to). It looks for a pending trigger on a 1/trigger_frequency grid (25 Hz by default), so a
  // frame comes up to 40 ms after its trigger; the next trigger waits for it.
  test::AravisGvFake fake("TIMERIG03");
  MonotonicHostClock clock;
  std::vector<Frame> frames;
  std::vector<std::int64_t> triggered_realtime_ns;
  {
    AravisCamera cam(test::AravisGvFake::address(), "", 4, clock);
    cam.set_trigger_mode(TriggerMode::software);
    cam.start();
    // Untriggered, it sends nothing (a free-running camera would send a dozen frames here).
    for (const HostTime quiet = clock.now() + milliseconds(500); clock.now() < quiet;) {
      cam.pump(milliseconds(50));
    }
    CHECK(cam.take_frames().empty());
    const auto take = [&] {
      for (auto& f : cam.take_frames()) {
        if (!frames.empty()) {
          f.owner.reset();  // hand the buffer back; the first frame keeps one of the four
          f.data = nullptr;
        }
        frames.push_back(std::move(f));
      }
    };
    for (int i = 0; i < 5; ++i) {
      triggered_realtime_ns.push_back(g_get_real_time() * 1000);
      cam.software_trigger();
      const HostTime deadline = clock.now() + seconds(1);
      const std::size_t before = frames.size();
      while (frames.size() == before && clock.now() < deadline) {
        cam.pump(milliseconds(50));
        take();
      }
    }
    cam.pump(milliseconds(300));
    take();
    cam.stop();
    // At most one frame per trigger, each exposed after its trigger (the fake stamps with the
    // host's realtime clock) and before the next one. A loaded host can lose a frame's packets on
    // loopback (a failed buffer, not a frame), so not every trigger need have one.
    INFO("failed buffers " << cam.counters().failed);
    REQUIRE(frames.size() >= 3);
    CHECK(frames.size() <= 5);
    std::vector<int> frames_in_interval(triggered_realtime_ns.size(), 0);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      CAPTURE(i);
      if (i > 0) {
        CHECK(frames[i].id > frames[i - 1].id);
      }
      REQUIRE(frames[i].camera_stamp.has_value());
      const std::int64_t exposed_ns = frames[i].camera_stamp->ns();
      REQUIRE(exposed_ns >= triggered_realtime_ns.front());
      const auto after = std::upper_bound(triggered_realtime_ns.begin(), triggered_realtime_ns.end(), exposed_ns);
      ++frames_in_interval[static_cast<std::size_t>(after - triggered_realtime_ns.begin()) - 1];
    }
    for (const int n : frames_in_interval) {
      CHECK(n <= 1);
    }
    // The first frame still holds its buffer (zero-copy): its pixels are readable in place.
    CHECK(frames.front().data != nullptr);
    CHECK(intensity_view(frames.front()).cols == frames.front().width);
    frames.clear();  // the buffers go back to the stream before the camera goes
  }
}

TEST_CASE("aravis: in Line0 trigger mode the Fake camera exposes at its trigger input's rate, not its frame rate") {
  arv_enable_interface("Fake");
  MonotonicHostClock clock;
  AravisCamera cam("Fake_1", "", 4, clock);
  cam.set_frame_rate(10.0);  // free running would be one frame per 100 ms
  cam.set_trigger_mode(TriggerMode::line);
  // The fake camera's stand-in for edges on Line0: a trigger source at 50 Hz.
  ArvFakeCamera* fake = arv_fake_device_get_fake_camera(ARV_FAKE_DEVICE(arv_camera_get_device(cam.native())));
  arv_fake_camera_set_trigger_frequency(fake, 50.0);
  cam.start();
  const auto frames = collect(cam, 20, seconds(10), clock);
  cam.stop();
  REQUIRE(frames.size() >= 20);
  const double period_ms = to_milliseconds(*frames.back().camera_stamp - *frames.front().camera_stamp) /
                           static_cast<double>(frames.back().id - frames.front().id);
  // The fake paces its trigger source with host sleeps (catching up after a late one), so the mean
  // period sits near 20 ms but not exactly on it; free running would give 100 ms.
  CHECK(period_ms >= 18.0);
  CHECK(period_ms < 40.0);
}

TEST_CASE("aravis: a camera that stops answering (control-lost) is a lost device, not a silent stall") {
  arv_enable_interface("Fake");
  MonotonicHostClock clock;
  AravisCamera cam("Fake_1", "", 4, clock);
  cam.start();
  cam.pump(milliseconds(200));
  (void)cam.take_frames();
  // What Aravis emits from its heartbeat when a GigE camera is unplugged or powered off.
  g_signal_emit_by_name(arv_camera_get_device(cam.native()), "control-lost");
  try {
    cam.pump(milliseconds(50));
    FAIL("a pump after control-lost must throw");
  } catch (const DeviceError& e) {
    CHECK(e.lost());
    CHECK_THAT(std::string(e.what()), Catch::Contains("Fake_1") && Catch::Contains("stopped answering"));
  }
}

TEST_CASE("aravis: the bench's pixel format and region are set on the camera, read back and delivered") {
  arv_enable_interface("Fake");
  MonotonicHostClock clock;
  AravisOptions options;
  options.device_id = "Fake_1";
  options.buffers = 4;
  options.stream.pixel_format = PixelFormat::bayer_rggb8;
  options.stream.width = 256;
  options.stream.height = 128;
  options.stream.exposure = microseconds(2000);
  AravisCamera cam(options, clock);
  const auto s = cam.settings();
  REQUIRE(s.has_value());
  CHECK(s->pixel_format == PixelFormat::bayer_rggb8);
  CHECK(s->device_format == "BayerRG8");
  CHECK(s->width == 256);
  CHECK(s->height == 128);
  REQUIRE(s->exposure.has_value());
  CHECK(to_microseconds(*s->exposure) == Approx(2000).margin(1));
  // Two restarts: every stream delivers.
  for (int stream = 0; stream < 3; ++stream) {
    cam.start();
    const auto frames = collect(cam, 3, seconds(10), clock);
    cam.stop();
    INFO("stream " << stream);
    REQUIRE(frames.size() >= 3);
    const Frame& f = frames.back();
    CHECK(f.format == PixelFormat::bayer_rggb8);
    CHECK(f.width == 256);
    CHECK(f.stride == 256);
    CHECK(IntensityReader::grid(f).width == 128);  // the green sites
  }
}

TEST_CASE("aravis: a pixel format the camera does not list is refused with the ones it does") {
  arv_enable_interface("Fake");
  MonotonicHostClock clock;
  AravisOptions options;
  options.device_id = "Fake_1";
  options.stream.pixel_format = PixelFormat::yuyv;
  CHECK_THROWS_WITH(AravisCamera(options, clock),
                    Catch::Contains("yuyv") && Catch::Contains("BayerRG8") && Catch::Contains("Mono16"));
  options.stream.pixel_format = PixelFormat::bayer_rggb10p;  // MIPI packing: no GenICam code at all
  CHECK_THROWS_WITH(AravisCamera(options, clock), Catch::Contains("bayer_rggb10p"));
}

namespace {
// GigE Vision bootstrap registers: the device's timestamp tick frequency, high and low words.
constexpr std::uint32_t kTickFrequencyHigh = 0x093c;
constexpr std::uint32_t kTickFrequencyLow = 0x0940;
// Where the ExposureAuto the fake lacks is kept: a register its own description leaves unused.
constexpr std::uint32_t kExposureAutoRegister = 0x8000;

// The fake's own GenICam description with an ExposureAuto (Off 0, Continuous 2), as most GigE
// cameras have, written to a file the fake can be built from.
std::string genicam_with_exposure_auto(const std::string& dir) {
  ArvFakeCamera* plain = arv_fake_camera_new("TIMERIGXML");
  std::size_t size = 0;
  const char* xml = arv_fake_camera_get_genicam_xml(plain, &size);
  std::string text(xml, size);
  g_object_unref(plain);
  const std::string feature = fmt::format(R"(
  <Enumeration Name="ExposureAuto" NameSpace="Standard">
    <EnumEntry Name="Off" NameSpace="Standard"><Value>0</Value></EnumEntry>
    <EnumEntry Name="Continuous" NameSpace="Standard"><Value>2</Value></EnumEntry>
    <pValue>ExposureAutoRegister</pValue>
  </Enumeration>
  <IntReg Name="ExposureAutoRegister" NameSpace="Custom">
    <Address>{:#x}</Address><Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort>
    <Sign>Unsigned</Sign><Endianess>BigEndian</Endianess>
  </IntReg>
)",
                                          kExposureAutoRegister);
  const auto end = text.rfind("</RegisterDescription>");
  REQUIRE(end != std::string::npos);
  text.insert(end, feature);
  const std::string path = dir + "/fake-exposure-auto.xml";
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST_CASE("aravis: ExposureAuto is turned off before the exposure is set") {
  const std::string dir = std::filesystem::temp_directory_path() / "timerig-aravis-exposure-auto";
  std::filesystem::create_directories(dir);
  test::AravisGvFake fake("TIMERIG02", genicam_with_exposure_auto(dir));
  fake.write_register(kExposureAutoRegister, 2);  // Continuous: the camera would override any exposure
  MonotonicHostClock clock;
  AravisCamera cam(test::AravisGvFake::address(), "", 4, clock);
  cam.set_exposure(microseconds(3000));
  CHECK(fake.read_register(kExposureAutoRegister) == 0);
  REQUIRE(cam.exposure().has_value());
  CHECK(to_microseconds(*cam.exposure()) == Approx(3000).margin(1));
  std::filesystem::remove_all(dir);
}

TEST_CASE("aravis: a GigE camera with a timestamp tick frequency of 0 gives host-time stamps, no camera time") {
  test::AravisGvFake fake("TIMERIG03");
  REQUIRE(fake.read_register(kTickFrequencyLow) != 0);  // the fake's own: a camera clock
  fake.write_register(kTickFrequencyHigh, 0);
  fake.write_register(kTickFrequencyLow, 0);
  MonotonicHostClock clock;
  AravisCamera cam(test::AravisGvFake::address(), "", 8, clock);
  cam.start();
  const auto frames = collect(cam, 5, seconds(10), clock);
  cam.stop();
  REQUIRE(frames.size() >= 5);
  for (const auto& f : frames) {
    CHECK_FALSE(f.camera_stamp.has_value());  // Aravis filled it from the host's wall clock
    REQUIRE(f.driver_stamp.has_value());      // the host's receive stamp, on the host clock
    CHECK(*f.driver_stamp <= f.arrival + milliseconds(1));
  }
}
