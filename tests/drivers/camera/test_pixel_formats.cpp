// Every pixel format through the LED detector's reader: frames written by the encoder from a known
// light image read back to that light (exactly where the format is lossless), in place where the
// layout allows, and every malformed frame refused with a message that says what is wrong.

#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include <opencv2/core.hpp>

#include "drivers/camera/frame_encoder.hpp"
#include "drivers/camera/intensity_reader.hpp"
#include "drivers/camera/mock/mock_sensor.hpp"
#include "drivers/camera/row_sums.hpp"

using namespace timerig;
using namespace timerig::drivers::camera;

namespace {

/// A dark frame with a lit band of rows in a column strip, plus a gradient so that rows differ.
cv::Mat test_light(int width, int height) {
  cv::Mat light(height, width, CV_32F);
  cv::RNG rng(7);
  rng.fill(light, cv::RNG::NORMAL, 20.0, 2.0);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      light.at<float>(r, c) += static_cast<float>(r % 17);
      if (r >= height / 3 && r < height / 2 && c >= width / 4 && c < width / 2) {
        light.at<float>(r, c) += 150.0F;
      }
    }
  }
  return light;
}

struct Encoded {
  std::vector<std::uint8_t> bytes;
  Frame frame;
};

Encoded encode(PixelFormat format, const cv::Mat& light, std::size_t stride = 0) {
  FrameEncoder encoder(format, {90, 0});
  Encoded e;
  e.frame.stride = static_cast<int>(encoder.encode(light, e.bytes, stride));
  e.frame.format = format;
  e.frame.bit_depth = encoder.bit_depth();
  e.frame.width = light.cols;
  e.frame.height = light.rows;
  e.frame.data = e.bytes.data();
  e.frame.size = e.bytes.size();
  e.frame.id = 42;
  return e;
}

/// The light each intensity sample should read: the quantized light at the format's depth, at
/// every pixel or (Bayer) at the green sites.
float expected_sample(PixelFormat format, const cv::Mat& light, int row, int col) {
  const int pixel = is_bayer(format) ? 2 * col + bayer_green_column(format, row) : col;
  const int bits = format == PixelFormat::mono16 ? 12 : default_bit_depth(format);
  const double scale = static_cast<double>(1U << (bits - 8));
  const double full = static_cast<double>((1U << bits) - 1U);
  const double q = std::clamp(static_cast<double>(cvRound(light.at<float>(row, pixel) * scale)), 0.0, full);
  if (format == PixelFormat::bayer_rggb10p) {
    return static_cast<float>(std::floor(q / 4));  // read at its high 8 bits
  }
  return static_cast<float>(q / scale);
}

}  // namespace

TEST_CASE("pixel formats: names parse back, and every format reads its light back through the reader") {
  for (const auto format : all_pixel_formats()) {
    CHECK(parse_pixel_format(to_string(format)) == format);
  }
  CHECK_FALSE(parse_pixel_format("rgb24"));
  CHECK_THAT(pixel_format_names(), Catch::Contains("bayer_rggb10p") && Catch::Contains("mjpeg"));

  const cv::Mat light = test_light(64, 48);
  IntensityReader reader;
  for (const auto format : all_pixel_formats()) {
    INFO(to_string(format));
    const Encoded e = encode(format, light);
    const cv::Size grid = IntensityReader::grid(e.frame);
    CHECK(grid.height == 48);
    CHECK(grid.width == (is_bayer(format) ? 32 : 64));
    const cv::Rect roi(grid.width / 8, 2, grid.width / 2 + 1, 40);
    std::vector<float> profile;
    reader.row_profile(e.frame, roi, profile);
    REQUIRE(profile.size() == 40);
    const cv::Mat image = reader.image(e.frame);
    REQUIRE(image.size() == grid);
    for (int r = 0; r < roi.height; ++r) {
      double expected = 0.0;
      for (int c = roi.x; c < roi.x + roi.width; ++c) {
        expected +=
            format == PixelFormat::mjpeg ? light.at<float>(roi.y + r, c) : expected_sample(format, light, roi.y + r, c);
      }
      expected /= roi.width;
      // JPEG at quality 90 is lossy: a row mean stays within a couple of DN.
      CHECK(profile[static_cast<std::size_t>(r)] == Approx(expected).margin(format == PixelFormat::mjpeg ? 2.5 : 1e-3));
      // The whole-frame image agrees with the region's profile (the same samples).
      double from_image = 0.0;
      for (int c = roi.x; c < roi.x + roi.width; ++c) {
        from_image += image.at<float>(roi.y + r, c);
      }
      CHECK(profile[static_cast<std::size_t>(r)] == Approx(from_image / roi.width).margin(1e-3));
    }
    if (format != PixelFormat::mjpeg) {
      // In place: the view reads the frame's own bytes.
      CHECK(intensity_view(e.frame).data == e.frame.data);
    }
  }
}

TEST_CASE("pixel formats: padded rows are read at their stride") {
  const cv::Mat light = test_light(32, 16);
  IntensityReader reader;
  for (const auto format : {PixelFormat::mono8, PixelFormat::yuyv, PixelFormat::bayer_rggb10p, PixelFormat::mono16}) {
    INFO(to_string(format));
    const Encoded e = encode(format, light, min_stride(format, 32) + 24);
    CHECK(static_cast<std::size_t>(e.frame.stride) == min_stride(format, 32) + 24);
    const cv::Size grid = IntensityReader::grid(e.frame);
    std::vector<float> profile;
    reader.row_profile(e.frame, cv::Rect(0, 0, grid.width, grid.height), profile);
    for (int r = 0; r < grid.height; ++r) {
      double expected = 0.0;
      for (int c = 0; c < grid.width; ++c) {
        expected += expected_sample(format, light, r, c);
      }
      CHECK(profile[static_cast<std::size_t>(r)] == Approx(expected / grid.width).margin(1e-3));
    }
  }
}

TEST_CASE("pixel formats: a Bayer mosaic is read at its green sites, whatever the colour order") {
  MockCameraParams params;
  params.width = 16;
  params.height = 8;
  params.led_roi = {0, 0, 16, 8};
  for (const auto format :
       {PixelFormat::bayer_rggb8, PixelFormat::bayer_grbg8, PixelFormat::bayer_gbrg8, PixelFormat::bayer_bggr8}) {
    INFO(to_string(format));
    int green = 0;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) {
        green += colour_response(format, r, c) == 1.0 ? 1 : 0;
        if (c == bayer_green_column(format, r)) {
          CHECK(colour_response(format, r, c) == 1.0);
        }
      }
    }
    CHECK(green == 2);  // two green sites per 2x2 block, one on each row
  }
}

TEST_CASE("pixel formats: malformed frames are refused with what is wrong, never read") {
  const cv::Mat light = test_light(64, 48);
  IntensityReader reader;
  std::vector<float> profile;
  const cv::Rect roi(0, 0, 8, 8);

  Encoded e = encode(PixelFormat::yuyv, light);
  Frame short_frame = e.frame;
  short_frame.size = 1000;
  CHECK_THROWS_AS(reader.row_profile(short_frame, roi, profile), FrameDataError);
  CHECK_THROWS_WITH(reader.row_profile(short_frame, roi, profile),
                    Catch::Contains("frame 42") && Catch::Contains("yuyv 64x48") && Catch::Contains("short"));
  Frame narrow = e.frame;
  narrow.stride = 100;
  CHECK_THROWS_WITH(reader.row_profile(narrow, roi, profile), Catch::Contains("needs 128 bytes"));
  Frame odd = e.frame;
  odd.width = 63;
  CHECK_THROWS_WITH(reader.row_profile(odd, roi, profile), Catch::Contains("even width"));
  Frame no_data = e.frame;
  no_data.data = nullptr;
  CHECK_THROWS_AS(reader.image(no_data), FrameDataError);
  CHECK_THROWS_WITH(reader.row_profile(e.frame, cv::Rect(60, 0, 8, 8), profile), Catch::Contains("outside"));

  Encoded wide = encode(PixelFormat::mono16, light);
  wide.frame.bit_depth = 8;
  CHECK_THROWS_WITH(reader.row_profile(wide.frame, roi, profile), Catch::Contains("8 bits per sample"));
  Encoded packed = encode(PixelFormat::bayer_rggb10p, light);
  packed.frame.width = 62;
  CHECK_THROWS_WITH(reader.row_profile(packed.frame, roi, profile), Catch::Contains("divisible by 4"));

  Encoded jpeg = encode(PixelFormat::mjpeg, light);
  Frame truncated = jpeg.frame;
  truncated.size = jpeg.bytes.size() / 2;
  CHECK_THROWS_WITH(reader.row_profile(truncated, roi, profile),
                    Catch::Contains("frame 42 (mjpeg 64x48") && Catch::Contains("truncated"));
  Frame resized = jpeg.frame;
  resized.width = 32;
  CHECK_THROWS_WITH(reader.row_profile(resized, roi, profile), Catch::Contains("the JPEG is 64x48"));
  std::vector<std::uint8_t> garbage(jpeg.bytes.size(), 0x5A);
  Frame not_jpeg = jpeg.frame;
  not_jpeg.data = garbage.data();
  CHECK_THROWS_WITH(reader.row_profile(not_jpeg, roi, profile), Catch::Contains("not a JPEG"));
  // Corrupt entropy-coded data between intact markers.
  std::vector<std::uint8_t> corrupt = jpeg.bytes;
  for (std::size_t i = corrupt.size() / 2; i < corrupt.size() - 2; ++i) {
    corrupt[i] = static_cast<std::uint8_t>(i * 37);
  }
  Frame scrambled = jpeg.frame;
  scrambled.data = corrupt.data();
  CHECK_THROWS_AS(reader.row_profile(scrambled, cv::Rect(0, 0, 64, 48), profile), FrameDataError);
  // The reader goes on after a bad frame.
  reader.row_profile(jpeg.frame, roi, profile);
  CHECK(profile.size() == 8);
}

TEST_CASE("pixel formats: MJPEG frames without Huffman tables (as UVC cameras send them) decode") {
  const cv::Mat light = test_light(64, 48);
  Encoded full = encode(PixelFormat::mjpeg, light);
  // Drop every DHT segment (FF C4 + length): decoders must fall back to the standard tables, which
  // are the ones the encoder used.
  std::vector<std::uint8_t> stripped;
  std::size_t i = 0;
  int removed = 0;
  while (i + 4 <= full.bytes.size()) {
    if (full.bytes[i] == 0xFF && full.bytes[i + 1] == 0xC4) {
      const std::size_t length = (static_cast<std::size_t>(full.bytes[i + 2]) << 8) | full.bytes[i + 3];
      i += 2 + length;
      ++removed;
      continue;
    }
    if (full.bytes[i] == 0xFF && full.bytes[i + 1] == 0xDA) {
      break;  // start of scan: the rest is entropy-coded data
    }
    stripped.push_back(full.bytes[i++]);
  }
  stripped.insert(stripped.end(), full.bytes.begin() + static_cast<std::ptrdiff_t>(i), full.bytes.end());
  REQUIRE(removed > 0);
  Frame frame = full.frame;
  frame.data = stripped.data();
  frame.size = stripped.size();
  IntensityReader reader;
  std::vector<float> with_tables;
  std::vector<float> without;
  reader.row_profile(full.frame, cv::Rect(0, 0, 64, 48), with_tables);
  reader.row_profile(frame, cv::Rect(0, 0, 64, 48), without);
  CHECK(with_tables == without);
}

TEST_CASE("row sums: every layout against a plain loop, at every start and length, up to the buffer's end") {
  std::mt19937 rng(3);
  for (int n = 0; n <= 200; n += 1 + n / 16) {
    for (int start = 0; start < 4; ++start) {
      // Buffers sized exactly to the last sample, so an over-read shows under ASan.
      std::vector<std::uint8_t> bytes(static_cast<std::size_t>(start + 4 * std::max(n, 1)));
      for (auto& b : bytes) {
        b = static_cast<std::uint8_t>(rng());
      }
      const std::uint8_t* p = bytes.data() + start;
      std::uint64_t u8 = 0;
      std::uint64_t u8_other = 0;
      std::uint64_t u16 = 0;
      std::uint64_t u16_other = 0;
      for (int k = 0; k < n; ++k) {
        u8 += p[k];
        u8_other += p[2 * k];
        u16 += p[2 * k] | (p[2 * k + 1] << 8);
        u16_other += p[4 * k] | (p[4 * k + 1] << 8);
      }
      INFO("n " << n << " start " << start);
      std::vector<std::uint8_t> exact_u8(p, p + n);
      CHECK(sum_u8(exact_u8.data(), n) == u8);
      std::vector<std::uint8_t> exact_other(p, p + std::max(0, 2 * n - 1));
      CHECK(sum_u8_every_other(exact_other.data(), n) == u8_other);
      std::vector<std::uint8_t> exact_u16(p, p + 2 * n);
      CHECK(sum_u16(exact_u16.data(), n) == u16);
      std::vector<std::uint8_t> exact_u16_other(p, p + std::max(0, 4 * n - 2));
      CHECK(sum_u16_every_other(exact_u16_other.data(), n) == u16_other);
    }
  }
  // RAW10: a row of 4-pixel groups, samples every second pixel from any first pixel, at their high
  // bytes; the region may end anywhere in the row.
  for (int width = 4; width <= 320; width += 4) {
    std::vector<std::uint8_t> row(static_cast<std::size_t>(width / 4 * 5));
    for (auto& b : row) {
      b = static_cast<std::uint8_t>(rng());
    }
    for (int first = 0; first < std::min(width, 7); ++first) {
      for (int n = 1; first + 2 * (n - 1) < width; n += 1 + n / 8) {
        std::uint64_t expected = 0;
        for (int k = 0; k < n; ++k) {
          const int q = first + 2 * k;
          expected += row[static_cast<std::size_t>(q / 4 * 5 + q % 4)];
        }
        INFO("width " << width << " first " << first << " n " << n);
        CHECK(sum_raw10_high_every_other(row.data(), first, n, row.size()) == expected);
      }
    }
  }
}
