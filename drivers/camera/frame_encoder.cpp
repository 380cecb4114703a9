#include "drivers/camera/frame_encoder.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include <turbojpeg.h>

namespace timerig::drivers::camera {

FrameEncoder::FrameEncoder(PixelFormat format, int jpeg_quality, int mono16_bits)
    : format_(format),
      quality_(std::clamp(jpeg_quality, 1, 100)),
      bits_(format == PixelFormat::mono16 ? mono16_bits : default_bit_depth(format)) {
  if (format_ == PixelFormat::mjpeg) {
    jpeg_ = tjInitCompress();
    if (jpeg_ == nullptr) {
      throw std::runtime_error(std::string("turbojpeg: cannot create a compressor: ") + tjGetErrorStr2(nullptr));
    }
  }
}

FrameEncoder::~FrameEncoder() {
  if (jpeg_ != nullptr) {
    tjDestroy(jpeg_);
  }
}

std::size_t FrameEncoder::encode(const cv::Mat& light, std::vector<std::uint8_t>& out, std::size_t stride) {
  CV_Assert(light.type() == CV_32FC1);
  const int w = light.cols;
  const int h = light.rows;
  if (const auto problem = dimension_problem(format_, w, h)) {
    throw std::invalid_argument("FrameEncoder: " + *problem);
  }
  const bool wide = bits_ > 8;
  // Rounded and clipped at the format's full scale (convertTo saturates at the type's range).
  const double full_scale = static_cast<double>((1U << bits_) - 1U);
  light.convertTo(quantized_, wide ? CV_16U : CV_8U, wide ? static_cast<double>(1U << (bits_ - 8)) : 1.0);
  if (wide && bits_ < 16) {
    cv::min(quantized_, full_scale, quantized_);
  }

  if (format_ == PixelFormat::mjpeg) {
    chroma_.assign(static_cast<std::size_t>((w + 1) / 2) * static_cast<std::size_t>(h), 128);
    const unsigned char* planes[3] = {quantized_.data, chroma_.data(), chroma_.data()};
    const int strides[3] = {static_cast<int>(quantized_.step[0]), (w + 1) / 2, (w + 1) / 2};
    unsigned long size = tjBufSize(w, h, TJSAMP_422);
    out.resize(size);
    unsigned char* buffer = out.data();
    if (tjCompressFromYUVPlanes(jpeg_, planes, w, strides, h, TJSAMP_422, &buffer, &size, quality_, TJFLAG_NOREALLOC) !=
        0) {
      throw std::runtime_error(std::string("turbojpeg: ") + tjGetErrorStr2(jpeg_));
    }
    out.resize(size);
    return 0;
  }

  const std::size_t row_bytes = min_stride(format_, w);
  stride = std::max(stride, row_bytes);
  out.assign(frame_bytes(format_, h, stride), 0);
  for (int r = 0; r < h; ++r) {
    std::uint8_t* dst = out.data() + static_cast<std::size_t>(r) * stride;
    if (!wide) {
      const std::uint8_t* src = quantized_.ptr<std::uint8_t>(r);
      switch (format_) {
        case PixelFormat::yuyv:
        case PixelFormat::uyvy: {
          const int y = format_ == PixelFormat::yuyv ? 0 : 1;
          for (int c = 0; c < w; ++c) {
            dst[2 * c + y] = src[c];
            dst[2 * c + 1 - y] = 128;
          }
          break;
        }
        default:
          std::memcpy(dst, src, static_cast<std::size_t>(w));
          break;
      }
      continue;
    }
    const std::uint16_t* src = quantized_.ptr<std::uint16_t>(r);
    if (format_ == PixelFormat::bayer_rggb10p) {
      for (int c = 0; c < w; c += 4) {
        std::uint8_t* group = dst + static_cast<std::size_t>(c / 4) * 5;
        group[4] = 0;
        for (int i = 0; i < 4; ++i) {
          group[i] = static_cast<std::uint8_t>(src[c + i] >> 2);
          group[4] = static_cast<std::uint8_t>(group[4] | ((src[c + i] & 3U) << (2 * i)));
        }
      }
      continue;
    }
    for (int c = 0; c < w; ++c) {
      dst[2 * c] = static_cast<std::uint8_t>(src[c] & 0xFF);
      dst[2 * c + 1] = static_cast<std::uint8_t>(src[c] >> 8);
    }
  }
  // nv12 / yu12: the neutral chroma planes after the luma.
  if (format_ == PixelFormat::nv12 || format_ == PixelFormat::yu12) {
    std::fill(out.begin() + static_cast<std::ptrdiff_t>(stride * static_cast<std::size_t>(h)), out.end(), 128);
  }
  return stride;
}

}  // namespace timerig::drivers::camera
