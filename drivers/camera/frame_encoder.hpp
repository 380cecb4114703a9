#pragma once
// Writes a sensor's light as the bytes a camera of a given pixel format delivers: what the mock
// camera and the emulated V4L2 device hand out, so every reader of every format is exercised on
// pixels whose light is known. `light` is CV_32FC1 (rows x columns of the sensor, in 8-bit DN,
// noise included); each sample is quantized at the format's depth (light x 2^(bits - 8), rounded,
// clipped at 0 and full scale, as an ADC does). Chroma is neutral (128): the scene is grey.
// MJPEG is baseline YCbCr 4:2:2, as UVC cameras send it, through libjpeg-turbo: at a quality and,
// where asked, with restart markers every `restart_interval` MCUs (16x8 pixels), as many cameras'
// encoders emit them.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/camera/pixel_format.hpp"

namespace timerig::drivers::camera {

struct JpegOptions {
  int quality = 85;          ///< 1..100
  int restart_interval = 0;  ///< MCUs between restart markers (the DRI segment); 0: none
};

class FrameEncoder {
 public:
  /// `mono16_bits`: the significant bits a mono16 stream carries (10, 12 or 16).
  explicit FrameEncoder(PixelFormat format, JpegOptions jpeg = {}, int mono16_bits = 12);
  ~FrameEncoder();
  FrameEncoder(const FrameEncoder&) = delete;
  FrameEncoder& operator=(const FrameEncoder&) = delete;

  [[nodiscard]] PixelFormat format() const { return format_; }
  [[nodiscard]] int bit_depth() const { return bits_; }
  /// Encodes `light` into `out` (resized to the frame's bytes). Rows of the first plane are
  /// `stride` bytes apart (0: no padding, min_stride()); the stride used is returned (0 for mjpeg).
  std::size_t encode(const cv::Mat& light, std::vector<std::uint8_t>& out, std::size_t stride = 0);

 private:
  struct Compressor;  ///< libjpeg's compressor and its buffers (opaque)
  void encode_jpeg(std::vector<std::uint8_t>& out);

  PixelFormat format_;
  JpegOptions jpeg_options_;
  int bits_;
  std::unique_ptr<Compressor> jpeg_;
  cv::Mat quantized_;
};

}  // namespace timerig::drivers::camera
