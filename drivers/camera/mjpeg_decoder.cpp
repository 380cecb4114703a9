#include "drivers/camera/mjpeg_decoder.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

#include <fmt/format.h>

#include "drivers/camera/intensity_view.hpp"
#include "drivers/camera/jpeg_restart_cutter.hpp"
#include "drivers/camera/libjpeg_errors.hpp"

namespace timerig::drivers::camera {

namespace {

enum class Decoded { ok, libjpeg_error, wrong_size, corrupt };

constexpr int kRowsPerRead = 16;

}  // namespace

struct MjpegDecoder::State {
  jpeg_decompress_struct cinfo{};
  ErrorManager err{};
  JpegRestartCutter cutter;
  std::vector<JSAMPLE> row;
  int image_width = 0;
  int image_height = 0;

  State() {
    cinfo.err = install_error_manager(err);
    if (setjmp(err.jump) != 0) {
      throw std::runtime_error(std::string("libjpeg: cannot create a decompressor: ") + err.message);
    }
    jpeg_create_decompress(&cinfo);
  }
  ~State() { jpeg_destroy_decompress(&cinfo); }
  State(const State&) = delete;
  State& operator=(const State&) = delete;
};

namespace {

// Everything between setjmp and a longjmp back to it is plain C data: no destructor is skipped.
Decoded decode_rows(MjpegDecoder::State& s, const std::uint8_t* jpeg, std::size_t size, int width, int height,
                    const cv::Rect& region, std::uint8_t* out, std::size_t out_step) {
  j_decompress_ptr c = &s.cinfo;
  s.err.warnings = 0;
  if (setjmp(s.err.jump) != 0) {
    jpeg_abort_decompress(c);
    return Decoded::libjpeg_error;
  }
  jpeg_mem_src(c, jpeg, static_cast<unsigned long>(size));
  jpeg_read_header(c, TRUE);
  s.image_width = static_cast<int>(c->image_width);
  s.image_height = static_cast<int>(c->image_height);
  if (s.image_width != width || s.image_height != height) {
    jpeg_abort_decompress(c);
    return Decoded::wrong_size;
  }
  c->out_color_space = JCS_GRAYSCALE;
  c->dct_method = JDCT_ISLOW;
  jpeg_start_decompress(c);
  auto x = static_cast<JDIMENSION>(region.x);
  auto w = static_cast<JDIMENSION>(region.width);
  jpeg_crop_scanline(c, &x, &w);
  if (region.y > 0) {
    jpeg_skip_scanlines(c, static_cast<JDIMENSION>(region.y));
  }
  const std::size_t shift = static_cast<std::size_t>(region.x) - x;
  // Several rows per call (libjpeg hands out up to an iMCU row at a time), into the scratch rows.
  JSAMPROW lines[kRowsPerRead];
  for (int i = 0; i < kRowsPerRead; ++i) {
    lines[i] = s.row.data() + static_cast<std::size_t>(i) * w;
  }
  for (int r = 0; r < region.height;) {
    const auto want = static_cast<JDIMENSION>(std::min(kRowsPerRead, region.height - r));
    const JDIMENSION got = jpeg_read_scanlines(c, lines, want);
    if (got == 0) {
      jpeg_abort_decompress(c);
      return Decoded::corrupt;
    }
    for (JDIMENSION i = 0; i < got; ++i, ++r) {
      std::memcpy(out + static_cast<std::size_t>(r) * out_step, lines[i] + shift,
                  static_cast<std::size_t>(region.width));
    }
  }
  jpeg_abort_decompress(c);  // the rows below the region are not needed
  return s.err.warnings > 0 ? Decoded::corrupt : Decoded::ok;
}

/// The payload ends with an end-of-image marker (UVC buffers may pad it with zeros).
bool ends_with_eoi(const std::uint8_t* p, std::size_t n) {
  while (n > 0 && p[n - 1] == 0) {
    --n;
  }
  return n >= 2 && p[n - 2] == 0xFF && p[n - 1] == 0xD9;
}

}  // namespace

MjpegDecoder::MjpegDecoder() : state_(std::make_unique<State>()) {}
MjpegDecoder::~MjpegDecoder() = default;

void MjpegDecoder::decode_luma(const std::uint8_t* jpeg, std::size_t size, int width, int height,
                               const cv::Rect& region, cv::Mat& out) {
  if (jpeg == nullptr || size < 4 || jpeg[0] != 0xFF || jpeg[1] != 0xD8) {
    throw FrameDataError(fmt::format("not a JPEG image ({} bytes without a start-of-image marker)", size));
  }
  if (!ends_with_eoi(jpeg, size)) {
    throw FrameDataError(fmt::format("truncated JPEG ({} bytes, no end-of-image marker)", size));
  }
  if (region.x < 0 || region.y < 0 || region.width <= 0 || region.height <= 0 || region.x + region.width > width ||
      region.y + region.height > height) {
    throw FrameDataError(fmt::format("region {}x{}+{}+{} lies outside the {}x{} frame", region.width, region.height,
                                     region.x, region.y, width, height));
  }
  out.create(region.height, region.width, CV_8UC1);
  // Cropped rows are at most the width rounded up to an iMCU (16 pixels).
  state_->row.resize(static_cast<std::size_t>(width + 16) * kRowsPerRead);
  // With restart markers, only the intervals over the region are entropy-decoded.
  const auto cut = state_->cutter.cut(jpeg, size, width, height, region);
  const Decoded decoded =
      cut ? decode_rows(*state_, cut->data, cut->size, cut->width, cut->height, cut->region, out.data, out.step[0])
          : decode_rows(*state_, jpeg, size, width, height, region, out.data, out.step[0]);
  switch (decoded) {
    case Decoded::ok:
      return;
    case Decoded::libjpeg_error:
      throw FrameDataError(fmt::format("undecodable JPEG: {}", state_->err.message));
    case Decoded::wrong_size:
      throw FrameDataError(fmt::format("the JPEG is {}x{}, the stream says {}x{}", state_->image_width,
                                       state_->image_height, width, height));
    case Decoded::corrupt:
      throw FrameDataError(
          fmt::format("corrupt JPEG data: {}", state_->err.warnings > 0 ? state_->err.first_warning : "rows missing"));
  }
}

}  // namespace timerig::drivers::camera
