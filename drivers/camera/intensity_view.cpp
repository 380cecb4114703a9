#include "drivers/camera/intensity_view.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "drivers/camera/row_sums.hpp"

namespace timerig::drivers::camera {

namespace {
unsigned word_at(const std::uint8_t* p) { return static_cast<unsigned>(p[0]) | (static_cast<unsigned>(p[1]) << 8); }

/// Bits per sample a format may declare: 8 for byte formats, 9..16 for word formats.
bool valid_depth(PixelFormat f, int bits) {
  switch (f) {
    case PixelFormat::mono16:
      return bits >= 9 && bits <= 16;
    case PixelFormat::bayer_rggb10:
    case PixelFormat::bayer_rggb10p:
      return bits == 10;
    case PixelFormat::bayer_rggb12:
      return bits == 12;
    default:
      return bits == 8;
  }
}
}  // namespace

std::uint64_t IntensityView::row_sum(int row, int col, int count) const {
  const std::uint8_t* p = data + static_cast<std::size_t>(row) * stride;
  const int f = first[static_cast<std::size_t>(row & 1)];
  switch (layout) {
    case Layout::u8:
      return sum_u8(p + f + col, count);
    case Layout::u8_every_other:
      return sum_u8_every_other(p + f + 2 * col, count);
    case Layout::u16:
      return sum_u16(p + 2 * (f + col), count);
    case Layout::u16_every_other:
      return sum_u16_every_other(p + 2 * (f + 2 * col), count);
    case Layout::raw10_every_other:
      return sum_raw10_high_every_other(p, f + 2 * col, count, row_bytes);
  }
  return 0;
}

unsigned IntensityView::sample(int row, int col) const {
  const std::uint8_t* p = data + static_cast<std::size_t>(row) * stride;
  const int f = first[static_cast<std::size_t>(row & 1)];
  switch (layout) {
    case Layout::u8:
      return p[f + col];
    case Layout::u8_every_other:
      return p[f + 2 * col];
    case Layout::u16:
      return word_at(p + 2 * (f + col));
    case Layout::u16_every_other:
      return word_at(p + 2 * (f + 2 * col));
    case Layout::raw10_every_other:
      return static_cast<unsigned>(sum_raw10_high_every_other(p, f + 2 * col, 1, row_bytes));
  }
  return 0;
}

cv::Size intensity_grid(PixelFormat format, int width, int height) {
  return {is_bayer(format) ? width / 2 : width, height};
}

std::string describe(const Frame& frame) {
  if (frame.format == PixelFormat::mjpeg) {
    return fmt::format("frame {} (mjpeg {}x{}, {} bytes)", frame.id, frame.width, frame.height, frame.size);
  }
  return fmt::format("frame {} ({} {}x{}, stride {}, {} bytes)", frame.id, to_string(frame.format), frame.width,
                     frame.height, frame.stride, frame.size);
}

IntensityView intensity_view(const Frame& frame) {
  const PixelFormat f = frame.format;
  if (f == PixelFormat::mjpeg) {
    throw std::invalid_argument("intensity_view: mjpeg frames are decoded, not viewed (IntensityReader)");
  }
  if (const auto problem = dimension_problem(f, frame.width, frame.height)) {
    throw FrameDataError(fmt::format("{}: {}", describe(frame), *problem));
  }
  const std::size_t row_bytes = min_stride(f, frame.width);
  if (frame.stride < 0 || static_cast<std::size_t>(frame.stride) < row_bytes) {
    throw FrameDataError(fmt::format("{}: a row of {} pixels needs {} bytes, more than the stride", describe(frame),
                                     frame.width, row_bytes));
  }
  const auto stride = static_cast<std::size_t>(frame.stride);
  const std::size_t needed = stride * static_cast<std::size_t>(frame.height - 1) + row_bytes;
  if (frame.data == nullptr || frame.size < needed) {
    throw FrameDataError(
        fmt::format("{}: the payload is short of the {} bytes its rows need", describe(frame), needed));
  }
  if (!valid_depth(f, frame.bit_depth)) {
    throw FrameDataError(fmt::format("{}: {} bits per sample is not a depth {} carries", describe(frame),
                                     frame.bit_depth, to_string(f)));
  }
  IntensityView v;
  v.data = frame.data;
  v.stride = stride;
  v.row_bytes = row_bytes;
  v.rows = frame.height;
  v.cols = intensity_grid(f, frame.width, frame.height).width;
  // RAW10 is read at its high bytes, which are 8-bit DN already (row_sums.hpp).
  v.to_dn = f == PixelFormat::bayer_rggb10p ? 1.0F : 1.0F / static_cast<float>(1U << (frame.bit_depth - 8));
  const std::array<int, 2> green{bayer_green_column(f, 0), bayer_green_column(f, 1)};
  switch (f) {
    case PixelFormat::mono8:
    case PixelFormat::nv12:
    case PixelFormat::yu12:
      v.layout = IntensityView::Layout::u8;
      break;
    case PixelFormat::yuyv:
      v.layout = IntensityView::Layout::u8_every_other;
      break;
    case PixelFormat::uyvy:
      v.layout = IntensityView::Layout::u8_every_other;
      v.first = {1, 1};
      break;
    case PixelFormat::mono16:
      v.layout = IntensityView::Layout::u16;
      break;
    case PixelFormat::bayer_rggb8:
    case PixelFormat::bayer_grbg8:
    case PixelFormat::bayer_gbrg8:
    case PixelFormat::bayer_bggr8:
      v.layout = IntensityView::Layout::u8_every_other;
      v.first = green;
      break;
    case PixelFormat::bayer_rggb10:
    case PixelFormat::bayer_rggb12:
      v.layout = IntensityView::Layout::u16_every_other;
      v.first = green;
      break;
    case PixelFormat::bayer_rggb10p:
      v.layout = IntensityView::Layout::raw10_every_other;
      v.first = green;
      break;
    case PixelFormat::mjpeg:
      break;
  }
  return v;
}

}  // namespace timerig::drivers::camera
