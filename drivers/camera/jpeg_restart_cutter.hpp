#pragma once
// A smaller JPEG holding only the restart intervals that cover a region of a frame.
//
// Baseline JPEG cannot be entropy-decoded for some columns of a row without decoding every column
// before them: each block's DC value is coded as a difference from the previous block's. A frame
// with restart markers (a DRI segment; many MJPEG cameras send one) resets that prediction every
// `restart_interval` MCUs and byte-aligns the data there, so each interval decodes on its own. When
// the intervals tile the MCU rows exactly, the intervals over a region's columns and rows form a
// valid image of their own: the frame's header with the new width and height, the selected
// intervals renumbered RST0..RST7 in order, and an end-of-image marker. Finding them costs a byte
// scan for 0xFF up to the region's last interval, far less than Huffman-decoding the rows.
//
// cut() declines (nullopt) whenever the frame is not such a frame: no restart interval, intervals
// that straddle rows, anything but one interleaved baseline scan, restart markers missing or out of
// sequence, or a region whose intervals would save too little. The caller then decodes the frame
// itself, and reports any corruption the usual way.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace timerig::drivers::camera {

/// The cut-down image and where the region lies in it.
struct JpegCut {
  const std::uint8_t* data;
  std::size_t size;
  int width;
  int height;
  cv::Rect region;
};

class JpegRestartCutter {
 public:
  /// `region` must lie inside the width x height frame. The result points into this cutter's
  /// buffer, valid until the next cut().
  std::optional<JpegCut> cut(const std::uint8_t* jpeg, std::size_t size, int width, int height, const cv::Rect& region);

 private:
  std::vector<std::uint8_t> out_;
  std::vector<std::size_t> starts_;  ///< offset of each restart interval's first byte
  std::vector<std::size_t> ends_;    ///< one past its last byte (where its marker begins)
};

}  // namespace timerig::drivers::camera
