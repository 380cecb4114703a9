#include "drivers/camera/v4l2/v4l2_stamps.hpp"

namespace timerig::drivers::camera {

StampMeaning v4l2_stamp_meaning(std::uint32_t flags) {
  switch (flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) {
    case V4L2_BUF_FLAG_TSTAMP_SRC_SOE:
      return StampMeaning::start_of_exposure;
    case V4L2_BUF_FLAG_TSTAMP_SRC_EOF:
      return StampMeaning::end_of_frame;
    default:
      return StampMeaning::unknown;
  }
}

std::optional<HostTime> v4l2_host_stamp(std::uint32_t flags, const timeval& stamp) {
  if ((flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    return std::nullopt;  // unknown or copied stamps are not on our clock
  }
  const std::int64_t ns = static_cast<std::int64_t>(stamp.tv_sec) * 1000000000 + stamp.tv_usec * 1000;
  if (ns == 0) {
    return std::nullopt;
  }
  return HostTime::from_ns(ns);
}

}  // namespace timerig::drivers::camera
