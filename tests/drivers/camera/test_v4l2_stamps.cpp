// The V4L2 backend's pure parts: what a buffer's flags say about its stamp, and the pixel formats.
// The streaming ioctl path runs against the emulated device in tests/v4l2_emulation.

#include <catch2/catch.hpp>

#include "core/errors.hpp"
#include "core/time/clock.hpp"
#include "drivers/camera/v4l2/v4l2_camera.hpp"
#include "drivers/camera/v4l2/v4l2_formats.hpp"
#include "drivers/camera/v4l2/v4l2_stamps.hpp"

using namespace timerig;
using namespace timerig::drivers::camera;

TEST_CASE("v4l2: TSTAMP_SRC flags give the stamp's meaning") {
  CHECK(v4l2_stamp_meaning(V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE) ==
        StampMeaning::start_of_exposure);
  CHECK(v4l2_stamp_meaning(V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF) ==
        StampMeaning::end_of_frame);
  CHECK(v4l2_stamp_meaning(V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) == StampMeaning::end_of_frame);  // EOF is 0
}

TEST_CASE("v4l2: only CLOCK_MONOTONIC stamps land on the host clock") {
  const timeval tv{12, 345678};
  const auto mono = v4l2_host_stamp(V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC, tv);
  REQUIRE(mono);
  CHECK(mono->ns() == 12345678000);
  CHECK_FALSE(v4l2_host_stamp(V4L2_BUF_FLAG_TIMESTAMP_COPY, tv));
  CHECK_FALSE(v4l2_host_stamp(V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN, tv));
  CHECK_FALSE(v4l2_host_stamp(V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC, timeval{0, 0}));
}

TEST_CASE("v4l2: fourccs map to pixel formats and back, and a missing device fails with its path") {
  CHECK(from_v4l2_fourcc(V4L2_PIX_FMT_GREY)->format == PixelFormat::mono8);
  CHECK(from_v4l2_fourcc(V4L2_PIX_FMT_Y12)->format == PixelFormat::mono16);
  CHECK(from_v4l2_fourcc(V4L2_PIX_FMT_Y12)->bit_depth == 12);
  CHECK(from_v4l2_fourcc(V4L2_PIX_FMT_MJPEG)->format == PixelFormat::mjpeg);
  CHECK(from_v4l2_fourcc(V4L2_PIX_FMT_SRGGB10P)->format == PixelFormat::bayer_rggb10p);
  CHECK(from_v4l2_fourcc(V4L2_PIX_FMT_NV12M)->planes == 2);
  CHECK_FALSE(from_v4l2_fourcc(V4L2_PIX_FMT_RGB24));
  for (const auto format : all_pixel_formats()) {
    INFO(to_string(format));
    const auto codes = v4l2_codes(format);
    REQUIRE_FALSE(codes.empty());
    for (const auto& code : codes) {
      CHECK(from_v4l2_fourcc(code.fourcc)->format == format);
    }
  }
  CHECK(fourcc_name(V4L2_PIX_FMT_YUYV) == "YUYV");
  MonotonicHostClock clock;
  V4l2Options options;
  options.device = "/dev/timerig-no-such-video";
  CHECK_THROWS_WITH(V4l2Camera(options, clock),
                    Catch::Contains("/dev/timerig-no-such-video") && Catch::Contains("open"));
}
