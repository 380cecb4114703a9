#pragma once
// Finding the LED in a frame and reading its light row by row.
//
// locate_led: the LED's region from the difference of a lit and a dark frame (OpenCV: absdiff,
// threshold at half the peak difference, largest connected component).
// row_profile: the mean brightness of each row of a region, the one per-frame cost of the LED
// procedure; it reads only the region's samples. Frames of every pixel format go through
// drivers::camera::IntensityReader (in place, or a region decode for MJPEG); this overload reads
// an image already in memory (8-bit, or the float light of IntensityReader::image()).
// find_band: the lit band of a background-subtracted profile, with hysteresis (a band starts above
// `high` and extends while above `low`), so noise neither starts a band nor splits one.

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace timerig::procedures::camera_latency {

struct LedLocation {
  cv::Rect roi;
  double contrast = 0.0;  ///< peak lit-minus-dark difference, DN
};

/// The LED region, or nullopt when the lit frame is no brighter than `min_contrast` anywhere.
std::optional<LedLocation> locate_led(const cv::Mat& dark, const cv::Mat& lit, double min_contrast);

/// out[i] = mean of row roi.y + i over columns [roi.x, roi.x + roi.width) of a CV_8UC1 or CV_32FC1 image.
void row_profile(const cv::Mat& frame, const cv::Rect& roi, std::vector<float>& out);

struct Band {
  int first = 0;          ///< first row of the band (index into the profile)
  int last = 0;           ///< last row, inclusive
  double sum = 0.0;       ///< total light over the band and `margin` rows either side
  double centroid = 0.0;  ///< light-weighted mean row over the same rows
  double peak = 0.0;
  /// Median of the rows at >= 90 % of the peak: a fully lit row's light to ~1e-3 (the partly lit
  /// rows near the top of a rolling band's sloped edges pass that cut too and pull it low; an even
  /// count takes the upper middle row), good for a threshold, not for the exposure's ratio.
  double plateau = 0.0;
  /// The light of every row summed above, the first at row `rows_first`: a caller that knows the
  /// band's geometry (line time, pulse width) reads the fully lit rows from it.
  int rows_first = 0;
  std::vector<float> rows;
};

/// The strongest band of `profile` (background already subtracted), or nullopt when no row passes `high`.
std::optional<Band> find_band(const std::vector<float>& profile, double high, double low, int margin = 2);

}  // namespace timerig::procedures::camera_latency
