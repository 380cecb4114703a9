#pragma once
// The pixel formats a bench camera delivers, under the one spelling bench files use. Each backend
// maps these names to its own codes (V4L2 fourcc, libcamera PixelFormat, GenICam PixelFormat); the
// layout facts here (row bytes, planes, Bayer order, MIPI packing) are what every reader of the
// pixels relies on.
//
//   mono8            8-bit grey
//   mono16           grey in 16-bit little-endian words; 10, 12 or 16 significant bits (LSB-aligned)
//   yuyv, uyvy       packed 4:2:2, 2 bytes per pixel (luma first / chroma first)
//   nv12             8-bit luma plane, then interleaved CbCr at half resolution in both directions
//   yu12             8-bit luma plane, then Cb and Cr planes at half resolution (I420)
//   mjpeg            one JPEG image per frame (baseline, as UVC cameras send it)
//   bayer_XXXX8      8-bit raw mosaic; XXXX is the colour order of the top-left 2x2 block
//   bayer_rggb10/12  10/12 significant bits in 16-bit little-endian words
//   bayer_rggb10p    MIPI CSI-2 RAW10: 4 pixels in 5 bytes (4 high bytes, then their 2 low bits)

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace timerig::drivers::camera {

enum class PixelFormat {
  mono8,
  mono16,
  yuyv,
  uyvy,
  nv12,
  yu12,
  mjpeg,
  bayer_rggb8,
  bayer_grbg8,
  bayer_gbrg8,
  bayer_bggr8,
  bayer_rggb10,
  bayer_rggb12,
  bayer_rggb10p,
};

std::string to_string(PixelFormat f);
/// The format a bench file names, or nullopt for a name outside the list.
std::optional<PixelFormat> parse_pixel_format(std::string_view name);
/// Every format, in the order above.
const std::vector<PixelFormat>& all_pixel_formats();
/// "mono8, mono16, ...": for error messages that list what is supported.
std::string pixel_format_names();
std::string pixel_format_names(const std::vector<PixelFormat>& formats);

[[nodiscard]] bool is_bayer(PixelFormat f);
[[nodiscard]] bool is_compressed(PixelFormat f);
/// Significant bits per sample when the device does not say otherwise (mono16: 16).
[[nodiscard]] int default_bit_depth(PixelFormat f);
/// Bytes of one row of `width` pixels of the first plane without padding; 0 for mjpeg.
[[nodiscard]] std::size_t min_stride(PixelFormat f, int width);
/// Bytes of a whole frame whose first plane has rows of `stride` bytes (chroma planes of nv12/yu12
/// follow at the same stride, halved for yu12); 0 for mjpeg.
[[nodiscard]] std::size_t frame_bytes(PixelFormat f, int height, std::size_t stride);
/// Why `width` x `height` cannot hold this format (odd width for 4:2:2, a width not a multiple of
/// 4 for RAW10...), or nullopt when it can.
[[nodiscard]] std::optional<std::string> dimension_problem(PixelFormat f, int width, int height);
/// Column of the first green site of `row` in a Bayer mosaic (0 or 1); green sites then repeat
/// every 2 columns, so every row has width/2 of them.
[[nodiscard]] int bayer_green_column(PixelFormat f, int row);

}  // namespace timerig::drivers::camera
