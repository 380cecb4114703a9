#pragma once
// What a V4L2 buffer's timestamp means, from its flags: the clock (only CLOCK_MONOTONIC stamps are
// on the canonical host clock; others are discarded rather than mislabelled) and the instant
// (V4L2_BUF_FLAG_TSTAMP_SRC_SOE: start of exposure; _EOF: last pixel received).

#include <cstdint>
#include <optional>

#include <linux/videodev2.h>

#include "core/time/timestamp.hpp"
#include "drivers/camera/frame.hpp"

namespace timerig::drivers::camera {

StampMeaning v4l2_stamp_meaning(std::uint32_t flags);
/// The buffer's stamp on the host clock, or nullopt when it is not CLOCK_MONOTONIC or is zero.
std::optional<HostTime> v4l2_host_stamp(std::uint32_t flags, const timeval& stamp);

}  // namespace timerig::drivers::camera
