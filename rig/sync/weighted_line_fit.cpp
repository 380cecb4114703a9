#include "rig/sync/weighted_line_fit.hpp"

#include <algorithm>

namespace timerig::rig {

void WeightedLineAccumulator::add(double x, double y, double w) {
  sw_ += w;
  swx_ += w * x;
  swxx_ += w * x * x;
  swy_ += w * y;
  swxy_ += w * x * y;
  ++n_;
}

LineFit WeightedLineAccumulator::solve(double slope_prior_var) const {
  LineFit f;
  f.n = n_;
  if (n_ == 0 || sw_ <= 0) {
    return f;
  }
  // Normal equations with the slope prior's information added to the xx term.
  const double sxx = swxx_ + 1.0 / slope_prior_var;
  const double det = sw_ * sxx - swx_ * swx_;
  f.a = (sxx * swy_ - swx_ * swxy_) / det;
  f.b = (sw_ * swxy_ - swx_ * swy_) / det;
  f.var_a = sxx / det;
  f.var_b = sw_ / det;
  f.cov_ab = -swx_ / det;
  return f;
}

double chi_square_scale(double weighted_sq_residuals, std::size_t n) {
  if (n <= 3) {
    return 1.0;
  }
  return std::max(1.0, weighted_sq_residuals / static_cast<double>(n - 2));
}

}  // namespace timerig::rig
