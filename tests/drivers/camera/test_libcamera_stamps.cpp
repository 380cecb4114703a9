// The clock of libcamera's SensorTimestamp (libcamera_stamps.hpp): libcamera 0.0.3's pipeline
// handlers fill it from the V4L2 buffer stamp, on CLOCK_MONOTONIC, whatever its documentation
// says; a stamp ahead of CLOCK_MONOTONIC can only be CLOCK_BOOTTIME (a machine that slept, under a
// libcamera that follows its documentation). Neither way may a suspend's offset shift a stamp.
// (A libcamera camera itself needs a media-controller device: live_camera_test streams from one
// where the machine has it and reports "skipped" with the reason where it does not.)

#include <catch2/catch.hpp>

#include "drivers/camera/libcamera/libcamera_stamps.hpp"

using namespace timerig;
using namespace timerig::drivers::camera;

TEST_CASE("libcamera: SensorTimestamp is taken as CLOCK_MONOTONIC unless only CLOCK_BOOTTIME can explain it") {
  const std::int64_t mono = 5'000'000'000;
  const std::int64_t slept = 3600'000'000'000;  // an hour suspended since boot
  const std::int64_t boot = mono + slept;
  // A frame exposed 20 ms ago, stamped on the monotonic clock as 0.0.3's handlers do: used as it is,
  // never moved by the hour the machine slept.
  const std::int64_t monotonic_stamp = mono - 20'000'000;
  CHECK(sensor_timestamp_clock(monotonic_stamp, mono, boot) == SensorClock::monotonic);
  CHECK(sensor_timestamp_to_host(monotonic_stamp, SensorClock::monotonic, slept).ns() == monotonic_stamp);
  // The same frame stamped on the boot-time clock lies an hour ahead of monotonic time.
  const std::int64_t boottime_stamp = boot - 20'000'000;
  CHECK(sensor_timestamp_clock(boottime_stamp, mono, boot) == SensorClock::boottime);
  CHECK(sensor_timestamp_to_host(boottime_stamp, SensorClock::boottime, slept).ns() == monotonic_stamp);
  // A machine that never slept: both clocks agree and so does the answer.
  CHECK(sensor_timestamp_clock(monotonic_stamp, mono, mono) == SensorClock::monotonic);
  // A stamp from the future of both clocks is not explained by either: kept as monotonic (the
  // procedure's own checks then see a frame stamped after its arrival).
  CHECK(sensor_timestamp_clock(boot + 10'000'000, mono, boot) == SensorClock::monotonic);
}
