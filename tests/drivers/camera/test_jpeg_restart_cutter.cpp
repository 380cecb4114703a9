// The restart-interval cut of an MJPEG frame: the luma it decodes to is the full decode's, bit for
// bit, wherever the region lies and whatever the chroma subsampling (frames from the mock's encoder
// and from OpenCV's); frames it cannot cut are declined and decoded in full, so a corrupt or odd
// frame is still reported, never misread.

#include <catch2/catch.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "drivers/camera/frame_encoder.hpp"
#include "drivers/camera/jpeg_restart_cutter.hpp"
#include "drivers/camera/mjpeg_decoder.hpp"

using namespace timerig::drivers::camera;

namespace {

/// Texture everywhere (every block has AC energy, DC varies), so a misplaced interval shows.
cv::Mat textured(int width, int height, int seed) {
  cv::Mat light(height, width, CV_32F);
  cv::RNG(static_cast<std::uint64_t>(seed)).fill(light, cv::RNG::UNIFORM, 0.0, 255.0);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      light.at<float>(r, c) = 0.5F * light.at<float>(r, c) + static_cast<float>((r + 3 * c) % 100);
    }
  }
  return light;
}

std::vector<std::uint8_t> mock_jpeg(const cv::Mat& light, int restart_interval) {
  FrameEncoder encoder(PixelFormat::mjpeg, {85, restart_interval});
  std::vector<std::uint8_t> bytes;
  encoder.encode(light, bytes);
  return bytes;
}

std::vector<std::uint8_t> opencv_jpeg(const cv::Mat& image, int restart_interval) {
  std::vector<std::uint8_t> bytes;
  REQUIRE(cv::imencode(".jpg", image, bytes,
                       {cv::IMWRITE_JPEG_QUALITY, 90, cv::IMWRITE_JPEG_RST_INTERVAL, restart_interval}));
  return bytes;
}

/// The region decoded through the decoder (cut where it can be) against the same pixels of a
/// whole-frame decode.
void check_region_matches_full_decode(const std::vector<std::uint8_t>& jpeg, int width, int height,
                                      const cv::Rect& region) {
  MjpegDecoder decoder;
  cv::Mat whole;
  cv::Mat part;
  decoder.decode_luma(jpeg.data(), jpeg.size(), width, height, cv::Rect(0, 0, width, height), whole);
  decoder.decode_luma(jpeg.data(), jpeg.size(), width, height, region, part);
  INFO("region " << region.width << "x" << region.height << "+" << region.x << "+" << region.y);
  CHECK(cv::countNonZero(part != whole(region)) == 0);
}

std::vector<cv::Rect> regions(int width, int height) {
  return {{width / 2, 0, width / 16, height},                   // the LED strip over every row
          {width / 2, 3 * height / 8, width / 16, height / 4},  // an LED spot
          {0, 0, 5, 3},                                         // the first pixels
          {width - 7, height - 5, 7, 5},                        // the last pixels (partial MCUs at the edge)
          {13, 11, 1, 1}};
}

}  // namespace

TEST_CASE("jpeg restart cut: the mock's 4:2:2 frames decode to the full decode's luma in every region") {
  for (const auto& [width, height] : {std::pair{320, 240}, std::pair{330, 246}}) {
    const cv::Mat light = textured(width, height, width);
    const int mcus_per_row = (width + 15) / 16;
    for (const int interval : {1, 2, 3, mcus_per_row}) {
      INFO(width << "x" << height << ", restart interval " << interval);
      const auto jpeg = mock_jpeg(light, interval);
      for (const cv::Rect& region : regions(width, height)) {
        check_region_matches_full_decode(jpeg, width, height, region);
      }
    }
  }
}

TEST_CASE("jpeg restart cut: OpenCV's 4:2:0 colour and greyscale frames cut the same way") {
  const cv::Mat grey = [] {
    cv::Mat m;
    textured(256, 200, 5).convertTo(m, CV_8U);
    return m;
  }();
  cv::Mat colour;
  cv::merge(std::vector<cv::Mat>{grey, 255 - grey, grey / 2}, colour);
  for (const int interval : {1, 4}) {
    for (const cv::Mat* image : std::initializer_list<const cv::Mat*>{&grey, &colour}) {
      INFO((image == &grey ? "grey" : "colour") << ", restart interval " << interval);
      const auto jpeg = opencv_jpeg(*image, interval);
      JpegRestartCutter cutter;
      const cv::Rect strip(128, 0, 16, 200);
      const auto cut = cutter.cut(jpeg.data(), jpeg.size(), 256, 200, strip);
      REQUIRE(cut.has_value());
      CHECK(cut->size < jpeg.size() / 2);
      CHECK(cut->height == 200);
      for (const cv::Rect& region : regions(256, 200)) {
        check_region_matches_full_decode(jpeg, 256, 200, region);
      }
    }
  }
}

TEST_CASE("jpeg restart cut: only the intervals over the region are kept") {
  const cv::Mat light = textured(320, 240, 1);
  JpegRestartCutter cutter;
  const auto jpeg = mock_jpeg(light, 2);  // 20 MCUs a row: 10 intervals of 32 pixels
  const auto cut = cutter.cut(jpeg.data(), jpeg.size(), 320, 240, cv::Rect(150, 40, 40, 30));
  REQUIRE(cut.has_value());
  // Columns 150..189 fall in intervals 4 and 5 (pixels 128..191); rows 40..69 in MCU rows 5..8.
  CHECK(cut->width == 64);
  CHECK(cut->height == 32);
  CHECK(cut->region == cv::Rect(22, 0, 40, 30));
}

TEST_CASE("jpeg restart cut: frames it cannot cut are declined and decoded in full") {
  const cv::Mat light = textured(320, 240, 2);
  JpegRestartCutter cutter;
  const cv::Rect strip(160, 0, 20, 240);
  // No restart markers.
  const auto plain = mock_jpeg(light, 0);
  CHECK_FALSE(cutter.cut(plain.data(), plain.size(), 320, 240, strip).has_value());
  // Intervals of 3 MCUs straddle the 20-MCU rows.
  const auto straddling = mock_jpeg(light, 3);
  CHECK_FALSE(cutter.cut(straddling.data(), straddling.size(), 320, 240, strip).has_value());
  // A region over most of the frame gains nothing from a cut.
  const auto every_mcu = mock_jpeg(light, 1);
  CHECK_FALSE(cutter.cut(every_mcu.data(), every_mcu.size(), 320, 240, cv::Rect(0, 0, 300, 240)).has_value());
  // A size other than the stream's.
  CHECK_FALSE(cutter.cut(every_mcu.data(), every_mcu.size(), 320, 480, strip).has_value());
  // A progressive frame (several scans).
  std::vector<std::uint8_t> progressive;
  cv::Mat grey;
  light.convertTo(grey, CV_8U);
  REQUIRE(cv::imencode(".jpg", grey, progressive, {cv::IMWRITE_JPEG_PROGRESSIVE, 1, cv::IMWRITE_JPEG_RST_INTERVAL, 1}));
  CHECK_FALSE(cutter.cut(progressive.data(), progressive.size(), 320, 240, strip).has_value());
  check_region_matches_full_decode(progressive, 320, 240, strip);
}

TEST_CASE("jpeg restart cut: a lost or renumbered restart marker is reported as corrupt, not cut around") {
  const cv::Mat light = textured(320, 240, 3);
  auto jpeg = mock_jpeg(light, 1);
  // The fifth restart marker (RST4) renumbered RST6.
  int seen = 0;
  for (std::size_t i = 0; i + 1 < jpeg.size(); ++i) {
    if (jpeg[i] == 0xFF && jpeg[i + 1] >= 0xD0 && jpeg[i + 1] <= 0xD7 && ++seen == 5) {
      REQUIRE(jpeg[i + 1] == 0xD4);
      jpeg[i + 1] = 0xD6;
      break;
    }
  }
  REQUIRE(seen == 5);
  JpegRestartCutter cutter;
  const cv::Rect strip(160, 0, 20, 240);
  CHECK_FALSE(cutter.cut(jpeg.data(), jpeg.size(), 320, 240, strip).has_value());
  MjpegDecoder decoder;
  cv::Mat out;
  CHECK_THROWS_WITH(decoder.decode_luma(jpeg.data(), jpeg.size(), 320, 240, strip, out),
                    Catch::Contains("corrupt JPEG data"));
}
