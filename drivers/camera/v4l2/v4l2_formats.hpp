#pragma once
// The V4L2 fourccs behind each pixel format name, and back. A name may have several codes (mono16:
// Y16, Y12, Y10 with their depths; nv12: NV12 and its two-plane NV12M; mjpeg: MJPG and JPEG); the
// backend picks the first one the device lists.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera/pixel_format.hpp"

namespace timerig::drivers::camera {

struct V4l2Code {
  std::uint32_t fourcc = 0;
  PixelFormat format = PixelFormat::mono8;
  int bit_depth = 8;
  int planes = 1;  ///< memory planes of a multi-planar buffer (NV12M: 2, YUV420M: 3)
};

/// The format of a fourcc timerig reads, or nullopt.
std::optional<V4l2Code> from_v4l2_fourcc(std::uint32_t fourcc);
/// The codes of a format, in order of preference.
std::vector<V4l2Code> v4l2_codes(PixelFormat format);
/// "YUYV", "MJPG", "pRAA": the four characters (big-endian codes flagged "-BE").
std::string fourcc_name(std::uint32_t fourcc);

}  // namespace timerig::drivers::camera
