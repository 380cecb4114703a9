#include "drivers/camera/frame.hpp"

#include <opencv2/core.hpp>

namespace timerig::drivers::camera {

std::string to_string(StampMeaning m) {
  switch (m) {
    case StampMeaning::start_of_exposure:
      return "start_of_exposure";
    case StampMeaning::end_of_readout:
      return "end_of_readout";
    case StampMeaning::end_of_frame:
      return "end_of_frame";
    case StampMeaning::buffer_dequeued:
      return "buffer_dequeued";
    case StampMeaning::unknown:
      break;
  }
  return "unknown";
}

std::string to_string(PixelFormat f) {
  switch (f) {
    case PixelFormat::mono8:
      return "mono8";
    case PixelFormat::mono16:
      return "mono16";
    case PixelFormat::yuyv:
      return "yuyv";
    case PixelFormat::other:
      break;
  }
  return "other";
}

cv::Mat Frame::view() const {
  const int type = format == PixelFormat::mono16 ? CV_16UC1 : CV_8UC1;
  if (data == nullptr || (format != PixelFormat::mono8 && format != PixelFormat::mono16)) {
    return {};
  }
  // OpenCV wants a non-const pointer for a header; the frame's pixels are never written through it.
  return cv::Mat(height, width, type, const_cast<std::uint8_t*>(data), static_cast<std::size_t>(stride));
}

}  // namespace timerig::drivers::camera
