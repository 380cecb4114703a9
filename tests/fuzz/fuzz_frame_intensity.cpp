// libFuzzer target for the LED detector's way into frames (IntensityReader: in-place views of
// every uncompressed format, the MJPEG region decoder). Whatever a device hands over — any format,
// size, stride, bit depth and payload — reading it must either give a profile or throw
// FrameDataError; never crash, never read outside the payload (ASan), never hang. Two views of each
// input: its bytes as the payload itself, and a valid frame of the format (light from the input,
// through FrameEncoder) cut short or corrupted where the input says.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/camera/frame_encoder.hpp"
#include "drivers/camera/intensity_reader.hpp"

using namespace timerig::drivers::camera;

namespace {

IntensityReader& reader() {
  static IntensityReader r;  // one per stream, as camera-latency keeps it: state carries across frames
  return r;
}

void read_frame(const Frame& f, const std::uint8_t* knobs) {
  try {
    const cv::Mat image = reader().image(f);
    const cv::Size grid = IntensityReader::grid(f);
    if (grid.width <= 0 || grid.height <= 0) {
      return;
    }
    const int x = knobs[0] % grid.width;
    const int y = knobs[1] % grid.height;
    const cv::Rect roi(x, y, 1 + knobs[2] % (grid.width - x), 1 + knobs[3] % (grid.height - y));
    std::vector<float> profile;
    reader().row_profile(f, roi, profile);
  } catch (const FrameDataError&) {
    // The expected outcome for a malformed frame.
  }
}

/// The size a JPEG's frame header declares (so that garbage after a valid header gets decoded).
bool jpeg_size(const std::uint8_t* p, std::size_t n, int& width, int& height) {
  for (std::size_t i = 0; i + 8 < n; ++i) {
    if (p[i] == 0xFF && (p[i + 1] == 0xC0 || p[i + 1] == 0xC1 || p[i + 1] == 0xC2)) {
      height = (p[i + 5] << 8) | p[i + 6];
      width = (p[i + 7] << 8) | p[i + 8];
      return width > 0 && height > 0 && width <= 1024 && height <= 1024;
    }
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 12) {
    return 0;
  }
  const auto& formats = all_pixel_formats();
  Frame f;
  f.id = 1;
  f.format = formats[data[0] % formats.size()];
  f.width = 1 + (data[1] | ((data[2] & 0x1) << 8));  // up to 512
  f.height = 1 + data[3] % 128;
  f.stride = static_cast<int>(min_stride(f.format, f.width)) + static_cast<int>(data[4] % 16) - 4;
  f.bit_depth = (data[5] & 0x80) != 0 ? default_bit_depth(f.format) : 1 + data[5] % 20;
  const std::uint8_t* knobs = data + 6;  // 4 bytes: the region
  const bool encode = (data[10] & 1) != 0;
  const std::uint8_t* payload = data + 11;
  const std::size_t payload_size = size - 11;

  if (!encode) {
    // The input's bytes are what the device filled, exactly as long as it says.
    std::vector<std::uint8_t> bytes(payload, payload + payload_size);
    f.data = bytes.data();
    f.size = bytes.size();
    if (f.format == PixelFormat::mjpeg) {
      jpeg_size(f.data, f.size, f.width, f.height);
    }
    read_frame(f, knobs);
    return 0;
  }
  // A valid frame of light from the input, then cut at the first payload byte's fraction and
  // corrupted at the positions the rest of the payload names.
  const int w = std::max(4, f.width / 4 * 4);
  const int h = std::max(2, f.height / 2 * 2);
  cv::Mat light(h, w, CV_32F);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      light.at<float>(r, c) = payload_size > 0 ? payload[(static_cast<std::size_t>(r) * w + c) % payload_size] : 0.0F;
    }
  }
  FrameEncoder encoder(f.format, {1 + data[5] % 100, data[4] >> 6});
  std::vector<std::uint8_t> bytes;
  f.stride = static_cast<int>(encoder.encode(light, bytes));
  f.width = w;
  f.height = h;
  f.bit_depth = encoder.bit_depth();
  if (payload_size > 0 && payload[0] < 64) {
    bytes.resize(bytes.size() * payload[0] / 64);  // truncated in transfer
  }
  for (std::size_t i = 1; i + 1 < payload_size && !bytes.empty(); i += 2) {
    bytes[(static_cast<std::size_t>(payload[i]) << 8 | payload[i + 1]) % bytes.size()] ^= 0x5A;
  }
  bytes.shrink_to_fit();  // so a read past the end is a heap overflow ASan reports
  f.data = bytes.data();
  f.size = bytes.size();
  read_frame(f, knobs);
  return 0;
}
