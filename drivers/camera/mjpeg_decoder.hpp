#pragma once
// Luma of MJPEG frames through libjpeg-turbo, decoding only what the LED detector needs: the rows
// above the region are skipped (jpeg_skip_scanlines: entropy decoding only, no IDCT), columns
// outside it are cropped (jpeg_crop_scanline: only the iMCU columns the region touches are
// transformed), chroma is never transformed (grayscale output from YCbCr needs only the Y
// component), and decoding stops after the region's last row. A frame with restart markers is
// first cut down to the restart intervals over the region (JpegRestartCutter), so the rows above
// it and the columns beside it are not even entropy-decoded; without them every row down to the
// region's last is. Frames from UVC cameras that omit their Huffman tables get the standard ones,
// as libjpeg-turbo does for Motion-JPEG.
//
// A payload that is not a baseline JPEG of the expected size, is cut short (no end-of-image
// marker) or makes libjpeg warn about corrupt data throws FrameDataError naming the problem; the
// decoder stays usable for the next frame.

#include <cstddef>
#include <cstdint>
#include <memory>

#include <opencv2/core.hpp>

namespace timerig::drivers::camera {

class MjpegDecoder {
 public:
  MjpegDecoder();
  ~MjpegDecoder();
  MjpegDecoder(const MjpegDecoder&) = delete;
  MjpegDecoder& operator=(const MjpegDecoder&) = delete;

  /// Luma of `region` (which must lie inside width x height) into `out` (CV_8UC1,
  /// region.height x region.width).
  void decode_luma(const std::uint8_t* jpeg, std::size_t size, int width, int height, const cv::Rect& region,
                   cv::Mat& out);

  struct State;  ///< libjpeg's decompressor and its error handling (opaque)

 private:
  std::unique_ptr<State> state_;
};

}  // namespace timerig::drivers::camera
