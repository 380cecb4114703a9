#pragma once
// How the LED detector sees an uncompressed frame: rows of light samples read in place from the
// frame's own memory (no copy, no conversion). Rows are the sensor's rows, so each keeps its own
// exposure timing; columns are one sample per pixel (the luma plane of nv12/yu12, the luma bytes
// of yuyv/uyvy), except for Bayer mosaics, which are read at their green sites only: width/2 per
// row, on every row, and the LED is a bright patch, so one colour site is enough. Samples are
// reported in 8-bit DN whatever the bit depth, so the detector's thresholds hold for every format.

#include <array>
#include <cstdint>
#include <string>

#include <opencv2/core/types.hpp>

#include "core/errors.hpp"
#include "drivers/camera/frame.hpp"

namespace timerig::drivers::camera {

/// A frame whose payload cannot be read as its format says (too short, garbage, truncated JPEG).
/// The stream may go on: the next frame can be fine.
class FrameDataError : public DeviceError {
 public:
  explicit FrameDataError(const std::string& what) : DeviceError(what, false) {}
};

struct IntensityView {
  enum class Layout {
    u8,                 ///< consecutive bytes
    u8_every_other,     ///< every second byte
    u16,                ///< consecutive little-endian words
    u16_every_other,    ///< every second word
    raw10_every_other,  ///< every second pixel of a MIPI CSI-2 RAW10 row, at its high 8 bits
  };
  Layout layout = Layout::u8;
  const std::uint8_t* data = nullptr;
  std::size_t stride = 0;     ///< bytes per sensor row
  std::size_t row_bytes = 0;  ///< bytes of a row that hold pixels (the rest is padding, or past the end)
  int rows = 0;
  int cols = 0;  ///< samples per row
  /// Where an even / odd row's first sample is: in bytes (u8 layouts), words (u16) or pixels (raw10).
  std::array<int, 2> first{0, 0};
  float to_dn = 1.0F;  ///< one sample unit in 8-bit DN: 2^(8 - bit depth) (RAW10: 1, high bytes)

  /// Sum of samples [col, col + count) of `row`, in sample units.
  [[nodiscard]] std::uint64_t row_sum(int row, int col, int count) const;
  /// One sample, in sample units.
  [[nodiscard]] unsigned sample(int row, int col) const;
};

/// The samples grid (columns x rows) of a format at a frame size.
cv::Size intensity_grid(PixelFormat format, int width, int height);
/// The view of an uncompressed frame. FrameDataError when the frame's size, stride, bit depth or
/// payload cannot hold what it claims; std::invalid_argument for mjpeg (see IntensityReader).
IntensityView intensity_view(const Frame& frame);
/// "frame 12 (yuyv 640x480, stride 1280, 614400 bytes)", for error messages.
std::string describe(const Frame& frame);

}  // namespace timerig::drivers::camera
