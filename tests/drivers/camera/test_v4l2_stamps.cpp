// The V4L2 backend's pure parts: what a buffer's flags say about its stamp, and the pixel formats.
// (umockdev emulates V4L2 control ioctls only from a recorded ioctl script of a real device, which
// this repository does not have; streaming cannot be emulated at all. The live V4L2 test skips
// when the machine has no /dev/video device.)

#include <catch2/catch.hpp>

#include "core/errors.hpp"
#include "core/time/clock.hpp"
#include "drivers/camera/v4l2/v4l2_camera.hpp"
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

TEST_CASE("v4l2: fourccs map to pixel formats; a missing device fails with its path") {
  CHECK(v4l2_pixel_format(V4L2_PIX_FMT_GREY) == PixelFormat::mono8);
  CHECK(v4l2_pixel_format(V4L2_PIX_FMT_Y16) == PixelFormat::mono16);
  CHECK(v4l2_pixel_format(V4L2_PIX_FMT_YUYV) == PixelFormat::yuyv);
  CHECK(v4l2_pixel_format(V4L2_PIX_FMT_MJPEG) == PixelFormat::other);
  MonotonicHostClock clock;
  CHECK_THROWS_WITH(V4l2Camera("/dev/timerig-no-such-video", "x", 4, clock),
                    Catch::Contains("/dev/timerig-no-such-video") && Catch::Contains("open"));
}
