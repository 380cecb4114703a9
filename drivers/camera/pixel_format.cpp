#include "drivers/camera/pixel_format.hpp"

#include <array>
#include <utility>

#include <fmt/format.h>

namespace timerig::drivers::camera {

namespace {
constexpr std::array<std::pair<PixelFormat, std::string_view>, 14> kNames{{
    {PixelFormat::mono8, "mono8"},
    {PixelFormat::mono16, "mono16"},
    {PixelFormat::yuyv, "yuyv"},
    {PixelFormat::uyvy, "uyvy"},
    {PixelFormat::nv12, "nv12"},
    {PixelFormat::yu12, "yu12"},
    {PixelFormat::mjpeg, "mjpeg"},
    {PixelFormat::bayer_rggb8, "bayer_rggb8"},
    {PixelFormat::bayer_grbg8, "bayer_grbg8"},
    {PixelFormat::bayer_gbrg8, "bayer_gbrg8"},
    {PixelFormat::bayer_bggr8, "bayer_bggr8"},
    {PixelFormat::bayer_rggb10, "bayer_rggb10"},
    {PixelFormat::bayer_rggb12, "bayer_rggb12"},
    {PixelFormat::bayer_rggb10p, "bayer_rggb10p"},
}};
}  // namespace

std::string to_string(PixelFormat f) {
  for (const auto& [format, name] : kNames) {
    if (format == f) {
      return std::string(name);
    }
  }
  return "unknown";
}

std::optional<PixelFormat> parse_pixel_format(std::string_view name) {
  for (const auto& [format, spelled] : kNames) {
    if (spelled == name) {
      return format;
    }
  }
  return std::nullopt;
}

const std::vector<PixelFormat>& all_pixel_formats() {
  static const std::vector<PixelFormat> all = [] {
    std::vector<PixelFormat> v;
    for (const auto& entry : kNames) {
      v.push_back(entry.first);
    }
    return v;
  }();
  return all;
}

std::string pixel_format_names(const std::vector<PixelFormat>& formats) {
  std::string out;
  for (const auto f : formats) {
    out += (out.empty() ? "" : ", ") + to_string(f);
  }
  return out;
}

std::string pixel_format_names() { return pixel_format_names(all_pixel_formats()); }

bool is_bayer(PixelFormat f) {
  switch (f) {
    case PixelFormat::bayer_rggb8:
    case PixelFormat::bayer_grbg8:
    case PixelFormat::bayer_gbrg8:
    case PixelFormat::bayer_bggr8:
    case PixelFormat::bayer_rggb10:
    case PixelFormat::bayer_rggb12:
    case PixelFormat::bayer_rggb10p:
      return true;
    default:
      return false;
  }
}

bool is_compressed(PixelFormat f) { return f == PixelFormat::mjpeg; }

int default_bit_depth(PixelFormat f) {
  switch (f) {
    case PixelFormat::mono16:
      return 16;
    case PixelFormat::bayer_rggb10:
    case PixelFormat::bayer_rggb10p:
      return 10;
    case PixelFormat::bayer_rggb12:
      return 12;
    default:
      return 8;
  }
}

std::size_t min_stride(PixelFormat f, int width) {
  const auto w = static_cast<std::size_t>(width > 0 ? width : 0);
  switch (f) {
    case PixelFormat::mono16:
    case PixelFormat::yuyv:
    case PixelFormat::uyvy:
    case PixelFormat::bayer_rggb10:
    case PixelFormat::bayer_rggb12:
      return 2 * w;
    case PixelFormat::bayer_rggb10p:
      return (w + 3) / 4 * 5;
    case PixelFormat::mjpeg:
      return 0;
    default:
      return w;
  }
}

std::size_t frame_bytes(PixelFormat f, int height, std::size_t stride) {
  const auto h = static_cast<std::size_t>(height > 0 ? height : 0);
  switch (f) {
    case PixelFormat::nv12:
      return stride * h + stride * ((h + 1) / 2);
    case PixelFormat::yu12:
      return stride * h + 2 * (stride / 2) * ((h + 1) / 2);
    case PixelFormat::mjpeg:
      return 0;
    default:
      return stride * h;
  }
}

std::optional<std::string> dimension_problem(PixelFormat f, int width, int height) {
  if (width <= 0 || height <= 0) {
    return fmt::format("{}x{} is not a frame size", width, height);
  }
  const bool even_width = f == PixelFormat::yuyv || f == PixelFormat::uyvy || is_bayer(f);
  if (even_width && width % 2 != 0) {
    return fmt::format("{} needs an even width, got {}", to_string(f), width);
  }
  if (is_bayer(f) && height % 2 != 0) {
    return fmt::format("{} needs an even height, got {}", to_string(f), height);
  }
  if ((f == PixelFormat::nv12 || f == PixelFormat::yu12) && (width % 2 != 0 || height % 2 != 0)) {
    return fmt::format("{} needs an even width and height, got {}x{}", to_string(f), width, height);
  }
  if (f == PixelFormat::bayer_rggb10p && width % 4 != 0) {
    return fmt::format("bayer_rggb10p packs 4 pixels in 5 bytes and needs a width divisible by 4, got {}", width);
  }
  return std::nullopt;
}

int bayer_green_column(PixelFormat f, int row) {
  const bool green_first_on_even_rows = f == PixelFormat::bayer_grbg8 || f == PixelFormat::bayer_gbrg8;
  const bool even = row % 2 == 0;
  return (green_first_on_even_rows == even) ? 0 : 1;
}

}  // namespace timerig::drivers::camera
