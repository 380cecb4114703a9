#include "procedures/camera_latency/led_detector.hpp"

#include <algorithm>
#include <cstdint>

#include <opencv2/imgproc.hpp>

#include "drivers/camera/row_sums.hpp"

namespace timerig::procedures::camera_latency {

std::optional<LedLocation> locate_led(const cv::Mat& dark, const cv::Mat& lit, double min_contrast) {
  cv::Mat diff;
  cv::subtract(lit, dark, diff);  // saturating: only brightening counts
  double peak = 0.0;
  cv::minMaxLoc(diff, nullptr, &peak);
  if (peak < min_contrast) {
    return std::nullopt;
  }
  cv::Mat mask;
  cv::threshold(diff, mask, peak / 2.0, 255, cv::THRESH_BINARY);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = -1;
  int best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area > best_area) {
      best_area = area;
      best = i;
    }
  }
  if (best < 0) {
    return std::nullopt;
  }
  cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
               stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  // Keep the columns well inside the spot (a diffuser's edge is dim), but every row: a rolling
  // shutter's timing lives in the rows.
  const int inset = box.width >= 8 ? box.width / 8 : 0;
  box.x += inset;
  box.width -= 2 * inset;
  return LedLocation{box, peak};
}

void row_profile(const cv::Mat& frame, const cv::Rect& roi, std::vector<float>& out) {
  CV_Assert(frame.type() == CV_8UC1 || frame.type() == CV_32FC1);
  CV_Assert(roi.x >= 0 && roi.y >= 0 && roi.x + roi.width <= frame.cols && roi.y + roi.height <= frame.rows);
  out.resize(static_cast<std::size_t>(roi.height));
  const float scale = 1.0F / static_cast<float>(roi.width);
  for (int r = 0; r < roi.height; ++r) {
    if (frame.type() == CV_8UC1) {
      const std::uint8_t* row = frame.ptr<std::uint8_t>(roi.y + r) + roi.x;
      out[static_cast<std::size_t>(r)] = static_cast<float>(drivers::camera::sum_u8(row, roi.width)) * scale;
    } else {
      const float* row = frame.ptr<float>(roi.y + r) + roi.x;
      double sum = 0.0;
      for (int c = 0; c < roi.width; ++c) {
        sum += row[c];
      }
      out[static_cast<std::size_t>(r)] = static_cast<float>(sum) * scale;
    }
  }
}

std::optional<Band> find_band(const std::vector<float>& profile, double high, double low, int margin) {
  const int n = static_cast<int>(profile.size());
  std::optional<Band> best;
  int r = 0;
  while (r < n) {
    if (profile[static_cast<std::size_t>(r)] <= high) {
      ++r;
      continue;
    }
    int first = r;
    int last = r;
    while (first > 0 && profile[static_cast<std::size_t>(first - 1)] > low) {
      --first;
    }
    while (last + 1 < n && profile[static_cast<std::size_t>(last + 1)] > low) {
      ++last;
    }
    Band band;
    band.first = first;
    band.last = last;
    double weighted = 0.0;
    band.rows_first = std::max(0, first - margin);
    for (int i = band.rows_first; i <= std::min(n - 1, last + margin); ++i) {
      const double v = profile[static_cast<std::size_t>(i)];
      band.rows.push_back(static_cast<float>(v));
      band.sum += v;
      weighted += v * i;
      band.peak = std::max(band.peak, v);
    }
    band.centroid = band.sum > 0 ? weighted / band.sum : 0.5 * (first + last);
    std::vector<double> top;
    for (int i = first; i <= last; ++i) {
      if (profile[static_cast<std::size_t>(i)] >= 0.9 * band.peak) {
        top.push_back(profile[static_cast<std::size_t>(i)]);
      }
    }
    std::nth_element(top.begin(), top.begin() + static_cast<std::ptrdiff_t>(top.size() / 2), top.end());
    band.plateau = top[top.size() / 2];
    if (!best || band.sum > best->sum) {
      best = std::move(band);
    }
    r = last + 1;
  }
  return best;
}

}  // namespace timerig::procedures::camera_latency
