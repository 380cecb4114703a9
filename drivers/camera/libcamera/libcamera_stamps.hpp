#pragma once
// The clock of libcamera's SensorTimestamp, as libcamera 0.0.3 (Debian 12) really fills it.
//
// Its control documentation (src/libcamera/control_ids.yaml) calls it the start of exposure of the
// first row on CLOCK_BOOTTIME. Every pipeline handler of 0.0.3 (uvcvideo.cpp, raspberrypi.cpp,
// simple.cpp, ipu3.cpp, rkisp1.cpp, vimc.cpp, imx8-isi.cpp) sets it to
// buffer->metadata().timestamp, which V4L2VideoDevice::dequeueBuffer (v4l2_videodevice.cpp)
// copies from the V4L2 buffer's timestamp: the kernel's CLOCK_MONOTONIC stamp (vb2), taken when
// the driver says (uvcvideo: the first packet of the frame; unicam: frame start). So it is
// CLOCK_MONOTONIC, our canonical clock, and marks a driver-defined instant, not necessarily the
// start of exposure. Moving it by BOOTTIME - MONOTONIC (the time the machine has been suspended)
// would shift every stamp by that much after a suspend and resume.
//
// A later libcamera that follows its documentation would stamp on CLOCK_BOOTTIME; such a stamp
// lies ahead of CLOCK_MONOTONIC once the machine has slept. A stream's clock is decided from its
// first stamp: a stamp later than MONOTONIC now can only be BOOTTIME. While the machine has never
// slept the two clocks agree and the question does not arise.

#include <cstdint>

#include "core/time/timestamp.hpp"

namespace timerig::drivers::camera {

enum class SensorClock { monotonic, boottime };

/// The clock of a stream whose first SensorTimestamp is `stamp_ns`, with both clocks read just
/// after that frame arrived.
inline SensorClock sensor_timestamp_clock(std::int64_t stamp_ns, std::int64_t monotonic_now_ns,
                                          std::int64_t boottime_now_ns) {
  constexpr std::int64_t kSlack = 1'000'000;  // reading order and clock granularity
  return (stamp_ns > monotonic_now_ns + kSlack && stamp_ns <= boottime_now_ns + kSlack) ? SensorClock::boottime
                                                                                        : SensorClock::monotonic;
}

/// A SensorTimestamp on the canonical (monotonic) clock.
inline HostTime sensor_timestamp_to_host(std::int64_t stamp_ns, SensorClock clock,
                                         std::int64_t boottime_minus_monotonic_ns) {
  return HostTime::from_ns(clock == SensorClock::boottime ? stamp_ns - boottime_minus_monotonic_ns : stamp_ns);
}

}  // namespace timerig::drivers::camera
