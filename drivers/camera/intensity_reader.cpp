#include "drivers/camera/intensity_reader.hpp"

#include <fmt/format.h>

#include "drivers/camera/row_sums.hpp"

namespace timerig::drivers::camera {

namespace {
void check_inside(const Frame& frame, const cv::Rect& roi) {
  const cv::Size g = IntensityReader::grid(frame);
  if (roi.x < 0 || roi.y < 0 || roi.width <= 0 || roi.height <= 0 || roi.x + roi.width > g.width ||
      roi.y + roi.height > g.height) {
    throw FrameDataError(fmt::format("{}: the region {}x{}+{}+{} lies outside its {}x{} samples", describe(frame),
                                     roi.width, roi.height, roi.x, roi.y, g.width, g.height));
  }
}
}  // namespace

void IntensityReader::decode(const Frame& frame, const cv::Rect& region) {
  try {
    jpeg_.decode_luma(frame.data, frame.size, frame.width, frame.height, region, luma_);
  } catch (const FrameDataError& e) {
    throw FrameDataError(fmt::format("{}: {}", describe(frame), e.what()));
  }
}

void IntensityReader::row_profile(const Frame& frame, const cv::Rect& roi, std::vector<float>& out) {
  check_inside(frame, roi);
  out.resize(static_cast<std::size_t>(roi.height));
  if (frame.format == PixelFormat::mjpeg) {
    decode(frame, roi);
    const float scale = 1.0F / static_cast<float>(roi.width);
    for (int r = 0; r < roi.height; ++r) {
      out[static_cast<std::size_t>(r)] = static_cast<float>(sum_u8(luma_.ptr<std::uint8_t>(r), roi.width)) * scale;
    }
    return;
  }
  const IntensityView view = intensity_view(frame);
  const float scale = view.to_dn / static_cast<float>(roi.width);
  for (int r = 0; r < roi.height; ++r) {
    out[static_cast<std::size_t>(r)] = static_cast<float>(view.row_sum(roi.y + r, roi.x, roi.width)) * scale;
  }
}

cv::Mat IntensityReader::image(const Frame& frame) {
  cv::Mat out;
  if (frame.format == PixelFormat::mjpeg) {
    if (frame.width <= 0 || frame.height <= 0) {
      throw FrameDataError(fmt::format("{}: no frame size", describe(frame)));
    }
    decode(frame, cv::Rect(0, 0, frame.width, frame.height));
    luma_.convertTo(out, CV_32F);
    return out;
  }
  const IntensityView view = intensity_view(frame);
  out.create(view.rows, view.cols, CV_32FC1);
  for (int r = 0; r < view.rows; ++r) {
    auto* row = out.ptr<float>(r);
    for (int c = 0; c < view.cols; ++c) {
      row[c] = static_cast<float>(view.sample(r, c)) * view.to_dn;
    }
  }
  return out;
}

}  // namespace timerig::drivers::camera
