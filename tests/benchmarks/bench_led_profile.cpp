// The per-frame cost of the LED detector: a row profile of a 640x480 mono8 frame, against
// cv::reduce (the obvious OpenCV way) and a full-frame cv::mean (one pass over the bytes: the
// memory-bandwidth floor). Goals: >= 5x faster than cv::reduce, within 2x of cv::mean.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>

#include <opencv2/core.hpp>

#include "procedures/camera_latency/led_detector.hpp"

namespace {
double best_us(const std::function<void()>& body) {
  // The fastest of several rounds, so another process's burst does not count against one side.
  double best = 1e300;
  for (int round = 0; round < 15; ++round) {
    constexpr int kReps = 300;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kReps; ++i) {
      body();
    }
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count() / kReps);
  }
  return best;
}
}  // namespace

int main() {
  cv::Mat frame(480, 640, CV_8U);
  cv::RNG rng(42);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  const cv::Rect full(0, 0, frame.cols, frame.rows);
  std::vector<float> profile;
  cv::Mat reduced;
  volatile double sink = 0;

  const double reduce_us = best_us([&] {
    cv::reduce(frame, reduced, 1, cv::REDUCE_SUM, CV_32S);
    sink = sink + reduced.at<int>(0);
  });
  const double mean_us = best_us([&] { sink = sink + cv::mean(frame)[0]; });
  const double profile_us = best_us([&] {
    timerig::procedures::camera_latency::row_profile(frame, full, profile);
    sink = sink + profile[0];
  });
  const cv::Rect strip(300, 0, 40, 480);  // a typical LED region: a diffuser strip over every row
  const double strip_us = best_us([&] {
    timerig::procedures::camera_latency::row_profile(frame, strip, profile);
    sink = sink + profile[0];
  });

  std::printf("row profile 640x480 mono8: %.2f us; cv::reduce %.2f us; cv::mean %.2f us; 40-column strip %.2f us\n",
              profile_us, reduce_us, mean_us, strip_us);
  std::printf("ratio cv::reduce / row_profile = %.1fx (goal >= 5x)\n", reduce_us / profile_us);
  std::printf("ratio row_profile / cv::mean   = %.2fx (goal <= 2x)\n", profile_us / mean_us);
  std::printf("ratio cv::reduce / strip       = %.1fx\n", reduce_us / strip_us);
  return 0;
}
