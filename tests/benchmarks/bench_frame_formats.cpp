// The LED detector's per-frame cost in every pixel format, against mono8 in the same run, at
// 640x480 and 1920x1080: the row profile of a typical LED region (a strip 1/16 of the width over
// every row: what camera-latency reads of each frame) and of the whole frame, through
// IntensityReader, in thread CPU time. Format and mono8 are timed in alternating rounds and the fastest round of each
// kept, so a burst from another process hits both alike. "warm" rereads one frame (the reader's
// own cost, as bench_led_profile measures mono8); "fresh" cycles through >= 64 MB of distinct
// frames, none in the cache, as a device's new buffers are not: there the cost follows the bytes
// a format spends per pixel.
// MJPEG: the region decode against a full cv::imdecode of the same frame (what reading it the
// obvious way costs), on the mock camera's dark frames and on a textured scene that gives the
// entropy decoder real work; without restart markers, and with one every MCU and every 4 MCUs
// (where the decoder cuts the frame down to the intervals over the region).
// Goals: every uncompressed format <= 1.5x mono8; MJPEG region decode >= 5x faster than
// cv::imdecode; a 1080p60 MJPEG stream (16.7 ms per frame) on one core with room to spare. A region
// decode without restart markers still entropy-decodes every row down to the region's last
// (baseline JPEG has no way to skip), so a strip over every row costs more than a spot in the
// middle; with them, only the intervals over the region are decoded.

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/camera/frame_encoder.hpp"
#include "drivers/camera/intensity_reader.hpp"

using namespace timerig::drivers::camera;

namespace {
// This thread's CPU time: a shared machine's other processes take the core away between slices, and
// the wall clock would count those slices against whichever side was running.
double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

double time_us(const std::function<void()>& body, int reps) {
  const double t0 = thread_cpu_us();
  for (int i = 0; i < reps; ++i) {
    body();
  }
  return (thread_cpu_us() - t0) / reps;
}

double best_us(const std::function<void()>& body, int reps) {
  double best = 1e300;
  for (int round = 0; round < 9; ++round) {
    best = std::min(best, time_us(body, reps));
  }
  return best;
}

/// The fastest of alternating rounds of `a` and `b`.
std::pair<double, double> best_pair_us(const std::function<void()>& a, const std::function<void()>& b, int reps) {
  double best_a = 1e300;
  double best_b = 1e300;
  for (int round = 0; round < 9; ++round) {
    best_a = std::min(best_a, time_us(a, reps));
    best_b = std::min(best_b, time_us(b, reps));
  }
  return {best_a, best_b};
}

cv::Mat dark_scene(int width, int height) {
  cv::Mat light(height, width, CV_32F);
  cv::RNG(11).fill(light, cv::RNG::NORMAL, 16.0, 2.0);
  light(cv::Rect(width / 2, 0, width / 16, height)) += 60.0;  // a lit diffuser strip
  return light;
}

cv::Mat textured_scene(int width, int height) {
  cv::Mat light(height, width, CV_32F);
  cv::RNG(12).fill(light, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat blurred;
  cv::blur(light, blurred, cv::Size(3, 3));  // edges and texture, like a room behind the LED
  return blurred;
}

struct Stream {
  std::vector<std::vector<std::uint8_t>> buffers;
  std::vector<Frame> frames;
  std::size_t next = 0;
  const Frame& take() { return frames[next++ % frames.size()]; }
};

/// Distinct copies of one frame, at least 64 MB of them.
Stream make_stream(PixelFormat format, const cv::Mat& light, int restart_interval = 0) {
  FrameEncoder encoder(format, {85, restart_interval});
  std::vector<std::uint8_t> bytes;
  Frame frame;
  frame.stride = static_cast<int>(encoder.encode(light, bytes));
  frame.format = format;
  frame.bit_depth = encoder.bit_depth();
  frame.width = light.cols;
  frame.height = light.rows;
  frame.size = bytes.size();
  Stream s;
  const std::size_t copies = std::max<std::size_t>(4, (64U << 20) / bytes.size() + 1);
  s.buffers.assign(copies, bytes);
  for (auto& b : s.buffers) {
    frame.data = b.data();
    s.frames.push_back(frame);
  }
  return s;
}

/// The LED strip in a frame's sample grid (Bayer grids have half the columns).
cv::Rect strip_of(const Frame& f) {
  const cv::Size g = IntensityReader::grid(f);
  const int scale = f.width / g.width;
  return {f.width / 2 / scale, 0, f.width / 16 / scale, g.height};
}

/// An LED spot instead of a strip: the strip's columns over the middle quarter of the rows.
cv::Rect spot_of(const Frame& f) {
  cv::Rect r = strip_of(f);
  r.y = 3 * r.height / 8;
  r.height /= 4;
  return r;
}

void run_size(int width, int height) {
  const cv::Mat light = dark_scene(width, height);
  IntensityReader reader;
  std::vector<float> profile;
  volatile float sink = 0;
  const int reps = width > 1000 ? 60 : 300;
  enum class Region { strip, spot, whole };
  const auto profiler = [&](Stream& s, Region region) {
    return [&s, &reader, &profile, &sink, region] {
      const Frame& f = s.take();
      reader.row_profile(f,
                         region == Region::strip  ? strip_of(f)
                         : region == Region::spot ? spot_of(f)
                                                  : cv::Rect(cv::Point(0, 0), IntensityReader::grid(f)),
                         profile);
      sink = sink + profile[0];
    };
  };

  Stream mono = make_stream(PixelFormat::mono8, light);
  Stream mono_warm = mono;
  mono_warm.frames.resize(1);
  std::printf("\n%dx%d (LED strip: %d columns x %d rows; ratio = time / mono8's in the same rounds)\n", width, height,
              strip_of(mono.frames[0]).width, height);
  std::printf("  %-14s %18s %6s %18s %6s %18s %6s\n", "format", "strip warm us", "ratio", "whole warm us", "ratio",
              "whole fresh us", "ratio");
  double worst_strip = 0;
  for (const auto format : all_pixel_formats()) {
    if (is_compressed(format)) {
      continue;
    }
    Stream s = make_stream(format, light);
    Stream warm = s;
    warm.frames.resize(1);
    const auto [strip, mono_strip] =
        best_pair_us(profiler(warm, Region::strip), profiler(mono_warm, Region::strip), reps);
    const auto [whole, mono_whole] =
        best_pair_us(profiler(warm, Region::whole), profiler(mono_warm, Region::whole), reps / 10);
    const auto [fresh, mono_fresh] = best_pair_us(profiler(s, Region::whole), profiler(mono, Region::whole), reps / 10);
    if (format != PixelFormat::mono8) {
      worst_strip = std::max(worst_strip, strip / mono_strip);
    }
    std::printf("  %-14s %8.2f (%7.2f) %6.2f %8.1f (%7.1f) %6.2f %8.1f (%7.1f) %6.2f\n", to_string(format).c_str(),
                strip, mono_strip, strip / mono_strip, whole, mono_whole, whole / mono_whole, fresh, mono_fresh,
                fresh / mono_fresh);
  }
  std::printf("  worst uncompressed LED-strip ratio %.2fx (goal <= 1.5x); (mono8's time of the same rounds)\n",
              worst_strip);

  double worst_strip_gain = 1e300;
  for (const bool textured : {false, true}) {
    for (const int restart : {0, 1, 4}) {
      Stream jpeg = make_stream(PixelFormat::mjpeg, textured ? textured_scene(width, height) : light, restart);
      const Frame& f = jpeg.frames[0];
      const cv::Mat encoded(1, static_cast<int>(f.size), CV_8U, const_cast<std::uint8_t*>(f.data));
      cv::Mat decoded;
      const auto imdecode_once = [&] {
        decoded = cv::imdecode(encoded, cv::IMREAD_COLOR);
        sink = sink + decoded.at<cv::Vec3b>(0, 0)[0];
      };
      const int n = std::max(4, reps / 30);
      const auto [imdecode, strip] = best_pair_us(imdecode_once, profiler(jpeg, Region::strip), n);
      const auto [imdecode2, spot] = best_pair_us(imdecode_once, profiler(jpeg, Region::spot), n);
      const double whole = best_us(profiler(jpeg, Region::whole), n);
      const double full = std::min(imdecode, imdecode2);
      if (restart > 0) {
        worst_strip_gain = std::min(worst_strip_gain, full / strip);
      }
      std::printf(
          "  mjpeg %-8s RST/%d MCU %7zu bytes: cv::imdecode %5.0f us; region decode: LED strip %5.0f us (%4.1fx "
          "faster), LED spot %5.0f us (%4.1fx), whole luma %5.0f us; strip = %4.1f%% of a 60 fps period\n",
          textured ? "textured" : "dark", restart, f.size, full, strip, full / strip, spot, full / spot, whole,
          strip / (1e6 / 60.0) * 100.0);
    }
  }
  std::printf("  worst LED-strip gain over cv::imdecode with restart markers %.1fx (goal >= 5x)\n", worst_strip_gain);
}
}  // namespace

int main() {
  run_size(640, 480);
  run_size(1920, 1080);
  return 0;
}
