#include "drivers/camera/v4l2/v4l2_formats.hpp"

#include <linux/videodev2.h>

#include <array>

namespace timerig::drivers::camera {

namespace {
constexpr std::array<V4l2Code, 19> kCodes{{
    {V4L2_PIX_FMT_GREY, PixelFormat::mono8, 8, 1},
    {V4L2_PIX_FMT_Y16, PixelFormat::mono16, 16, 1},
    {V4L2_PIX_FMT_Y12, PixelFormat::mono16, 12, 1},
    {V4L2_PIX_FMT_Y10, PixelFormat::mono16, 10, 1},
    {V4L2_PIX_FMT_YUYV, PixelFormat::yuyv, 8, 1},
    {V4L2_PIX_FMT_UYVY, PixelFormat::uyvy, 8, 1},
    {V4L2_PIX_FMT_NV12, PixelFormat::nv12, 8, 1},
    {V4L2_PIX_FMT_NV12M, PixelFormat::nv12, 8, 2},
    {V4L2_PIX_FMT_YUV420, PixelFormat::yu12, 8, 1},
    {V4L2_PIX_FMT_YUV420M, PixelFormat::yu12, 8, 3},
    {V4L2_PIX_FMT_MJPEG, PixelFormat::mjpeg, 8, 1},
    {V4L2_PIX_FMT_JPEG, PixelFormat::mjpeg, 8, 1},
    {V4L2_PIX_FMT_SRGGB8, PixelFormat::bayer_rggb8, 8, 1},
    {V4L2_PIX_FMT_SGRBG8, PixelFormat::bayer_grbg8, 8, 1},
    {V4L2_PIX_FMT_SGBRG8, PixelFormat::bayer_gbrg8, 8, 1},
    {V4L2_PIX_FMT_SBGGR8, PixelFormat::bayer_bggr8, 8, 1},
    {V4L2_PIX_FMT_SRGGB10, PixelFormat::bayer_rggb10, 10, 1},
    {V4L2_PIX_FMT_SRGGB12, PixelFormat::bayer_rggb12, 12, 1},
    {V4L2_PIX_FMT_SRGGB10P, PixelFormat::bayer_rggb10p, 10, 1},
}};
}  // namespace

std::optional<V4l2Code> from_v4l2_fourcc(std::uint32_t fourcc) {
  for (const auto& code : kCodes) {
    if (code.fourcc == fourcc) {
      return code;
    }
  }
  return std::nullopt;
}

std::vector<V4l2Code> v4l2_codes(PixelFormat format) {
  std::vector<V4l2Code> out;
  for (const auto& code : kCodes) {
    if (code.format == format) {
      out.push_back(code);
    }
  }
  return out;
}

std::string fourcc_name(std::uint32_t fourcc) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const auto c = static_cast<char>((fourcc >> (8 * i)) & 0x7F);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  if ((fourcc & (1U << 31)) != 0) {
    s += "-BE";
  }
  return s;
}

}  // namespace timerig::drivers::camera
