#include "drivers/camera/frame_encoder.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "drivers/camera/libjpeg_errors.hpp"

#include <jerror.h>

namespace timerig::drivers::camera {

namespace {

constexpr int kMcuWidth = 16;  // 4:2:2: two luma blocks across, one down
constexpr int kMcuHeight = 8;

// Compressed bytes go straight into the frame's buffer, sized beforehand for the worst case; a
// frame that would not fit is libjpeg's error, not a reallocation behind the vector's back.
struct BufferDestination {
  jpeg_destination_mgr pub;
  std::uint8_t* data;
  std::size_t capacity;
};

void init_destination(j_compress_ptr c) {
  auto* d = reinterpret_cast<BufferDestination*>(c->dest);
  d->pub.next_output_byte = d->data;
  d->pub.free_in_buffer = d->capacity;
}

boolean empty_output_buffer(j_compress_ptr c) {
  c->err->msg_code = JERR_BUFFER_SIZE;
  (*c->err->error_exit)(reinterpret_cast<j_common_ptr>(c));
  return FALSE;
}

void term_destination(j_compress_ptr /*c*/) {}

}  // namespace

struct FrameEncoder::Compressor {
  jpeg_compress_struct cinfo{};
  ErrorManager err{};
  BufferDestination dest{};
  cv::Mat padded;                    ///< luma padded to whole MCUs, when the frame is not
  std::vector<std::uint8_t> chroma;  ///< one row of neutral chroma, every chroma row's source

  Compressor() {
    cinfo.err = install_error_manager(err);
    if (setjmp(err.jump) != 0) {
      throw std::runtime_error(std::string("libjpeg: cannot create a compressor: ") + err.message);
    }
    jpeg_create_compress(&cinfo);
    dest.pub.init_destination = init_destination;
    dest.pub.empty_output_buffer = empty_output_buffer;
    dest.pub.term_destination = term_destination;
    cinfo.dest = &dest.pub;
  }
  ~Compressor() { jpeg_destroy_compress(&cinfo); }
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
};

namespace {

// Everything between setjmp and a longjmp back to it is plain C data: no destructor is skipped.
// Returns the compressed size, or 0 after libjpeg's error (the message is in c.err).
std::size_t compress_422(jpeg_compress_struct& c, ErrorManager& err, const cv::Mat& luma, int width, int height,
                         const std::uint8_t* chroma, JpegOptions options) {
  if (setjmp(err.jump) != 0) {
    jpeg_abort_compress(&c);
    return 0;
  }
  c.image_width = static_cast<JDIMENSION>(width);
  c.image_height = static_cast<JDIMENSION>(height);
  c.input_components = 3;
  c.in_color_space = JCS_YCbCr;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, options.quality, TRUE);
  c.raw_data_in = TRUE;  // planes as they are: luma full size, chroma half width
  c.comp_info[0].h_samp_factor = 2;
  c.comp_info[0].v_samp_factor = 1;
  for (int i = 1; i < 3; ++i) {
    c.comp_info[i].h_samp_factor = 1;
    c.comp_info[i].v_samp_factor = 1;
  }
  c.dct_method = JDCT_ISLOW;
  c.restart_interval = static_cast<unsigned int>(options.restart_interval);
  jpeg_start_compress(&c, TRUE);
  JSAMPROW y_rows[kMcuHeight];
  JSAMPROW c_rows[kMcuHeight];
  JSAMPARRAY planes[3] = {y_rows, c_rows, c_rows};
  for (int top = 0; top < height; top += kMcuHeight) {
    for (int i = 0; i < kMcuHeight; ++i) {
      // Rows past the bottom repeat the last one, as libjpeg pads an image itself.
      y_rows[i] = const_cast<JSAMPROW>(luma.ptr<std::uint8_t>(std::min(top + i, height - 1)));
      c_rows[i] = const_cast<JSAMPROW>(chroma);
    }
    jpeg_write_raw_data(&c, planes, kMcuHeight);
  }
  jpeg_finish_compress(&c);
  return c.dest->next_output_byte - reinterpret_cast<BufferDestination*>(c.dest)->data;
}

}  // namespace

FrameEncoder::FrameEncoder(PixelFormat format, JpegOptions jpeg, int mono16_bits)
    : format_(format),
      jpeg_options_(jpeg),
      bits_(format == PixelFormat::mono16 ? mono16_bits : default_bit_depth(format)) {
  jpeg_options_.quality = std::clamp(jpeg_options_.quality, 1, 100);
  jpeg_options_.restart_interval = std::clamp(jpeg_options_.restart_interval, 0, 65535);
  if (format_ == PixelFormat::mjpeg) {
    jpeg_ = std::make_unique<Compressor>();
  }
}

FrameEncoder::~FrameEncoder() = default;

void FrameEncoder::encode_jpeg(std::vector<std::uint8_t>& out) {
  const int w = quantized_.cols;
  const int h = quantized_.rows;
  Compressor& z = *jpeg_;
  // Raw data is handed over in whole MCUs: columns past the right edge repeat the last one.
  const int padded_width = (w + kMcuWidth - 1) / kMcuWidth * kMcuWidth;
  const cv::Mat* luma = &quantized_;
  if (padded_width != w) {
    cv::copyMakeBorder(quantized_, z.padded, 0, 0, 0, padded_width - w, cv::BORDER_REPLICATE);
    luma = &z.padded;
  }
  z.chroma.assign(static_cast<std::size_t>(padded_width / 2), 128);
  // Worst case: 4:2:2 never needs more than two bytes a pixel plus markers (as tjBufSize allows).
  const std::size_t bound = static_cast<std::size_t>(padded_width) *
                                static_cast<std::size_t>((h + kMcuHeight - 1) / kMcuHeight * kMcuHeight) * 4 +
                            2048;
  out.resize(bound);
  z.dest.data = out.data();
  z.dest.capacity = bound;
  const std::size_t size = compress_422(z.cinfo, z.err, *luma, w, h, z.chroma.data(), jpeg_options_);
  if (size == 0) {
    throw std::runtime_error(std::string("libjpeg: cannot compress the frame: ") + z.err.message);
  }
  out.resize(size);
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
    encode_jpeg(out);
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
