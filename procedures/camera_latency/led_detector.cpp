#include "procedures/camera_latency/led_detector.hpp"

#include <algorithm>
#include <cstdint>

#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

namespace {
std::uint32_t row_sum(const std::uint8_t* p, int n) {
  std::uint32_t sum = 0;
  int i = 0;
#if defined(__SSE2__)
  __m128i acc = _mm_setzero_si128();
  const __m128i zero = _mm_setzero_si128();
  for (; i + 16 <= n; i += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i));
    acc = _mm_add_epi64(acc, _mm_sad_epu8(v, zero));
  }
  sum = static_cast<std::uint32_t>(_mm_cvtsi128_si32(acc)) +
        static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_srli_si128(acc, 8)));
#endif
  for (; i < n; ++i) {
    sum += p[i];
  }
  return sum;
}
}  // namespace

void row_profile(const cv::Mat& frame, const cv::Rect& roi, std::vector<float>& out) {
  CV_Assert(frame.type() == CV_8UC1);
  out.resize(static_cast<std::size_t>(roi.height));
  const float scale = 1.0F / static_cast<float>(roi.width);
  for (int r = 0; r < roi.height; ++r) {
    const std::uint8_t* row = frame.ptr<std::uint8_t>(roi.y + r) + roi.x;
    out[static_cast<std::size_t>(r)] = static_cast<float>(row_sum(row, roi.width)) * scale;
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
    for (int i = std::max(0, first - margin); i <= std::min(n - 1, last + margin); ++i) {
      const double v = profile[static_cast<std::size_t>(i)];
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
      best = band;
    }
    r = last + 1;
  }
  return best;
}

}  // namespace timerig::procedures::camera_latency
