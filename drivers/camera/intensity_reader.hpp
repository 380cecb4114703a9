#pragma once
// The LED detector's one way into a frame of any format: the per-frame row profile over the LED
// region (read in place for uncompressed formats, a region decode for MJPEG) and, for the few
// frames that locate the LED, the whole frame's light as an image. Values are 8-bit DN; the grid is
// intensity_grid() (Bayer frames: their green sites). One reader per stream keeps the JPEG
// decoder and its buffers between frames.

#include <vector>

#include <opencv2/core.hpp>

#include "drivers/camera/frame.hpp"
#include "drivers/camera/intensity_view.hpp"
#include "drivers/camera/mjpeg_decoder.hpp"

namespace timerig::drivers::camera {

class IntensityReader {
 public:
  /// The frame's sample grid (columns x rows).
  [[nodiscard]] static cv::Size grid(const Frame& frame) {
    return intensity_grid(frame.format, frame.width, frame.height);
  }
  /// out[i] = mean of row roi.y + i over columns [roi.x, roi.x + roi.width), reading only the
  /// region. FrameDataError for a payload that cannot be read or a region outside the grid.
  void row_profile(const Frame& frame, const cv::Rect& roi, std::vector<float>& out);
  /// The whole frame's light (CV_32FC1, grid size): a copy, for locating the LED.
  cv::Mat image(const Frame& frame);

 private:
  void decode(const Frame& frame, const cv::Rect& region);
  MjpegDecoder jpeg_;
  cv::Mat luma_;
};

}  // namespace timerig::drivers::camera
