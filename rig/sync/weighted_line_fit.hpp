#pragma once
// Weighted least-squares line y = a + b x with a Gaussian prior on the slope (so one point already
// gives a defined fit: offset known, drift as uncertain as the prior says). x in seconds relative to
// the caller's reference, y in ns relative to the caller's reference, weights 1/sigma^2.

#include <cstddef>

namespace timerig::rig {

struct LineFit {
  double a = 0;  ///< value at x = 0 (ns)
  double b = 0;  ///< slope (ns per s, i.e. ppb)
  double var_a = 0;
  double var_b = 0;
  double cov_ab = 0;
  std::size_t n = 0;
  /// Residual chi-square per degree of freedom, floored at 1: inflates the covariance when the
  /// points scatter more than their weights claim.
  double scale = 1;

  [[nodiscard]] double at(double x) const { return a + b * x; }
  [[nodiscard]] double variance_at(double x) const { return scale * (var_a + 2 * x * cov_ab + x * x * var_b); }
};

class WeightedLineAccumulator {
 public:
  void add(double x, double y, double w);
  [[nodiscard]] std::size_t count() const { return n_; }
  /// The fit of the points added so far; `slope_prior_var` in (ns/s)^2. The scale is left at 1:
  /// set it with the residuals (see chi_square_scale).
  [[nodiscard]] LineFit solve(double slope_prior_var) const;

 private:
  double sw_ = 0, swx_ = 0, swxx_ = 0, swy_ = 0, swxy_ = 0;
  std::size_t n_ = 0;
};

/// max(1, chi^2 / (n - 2)) from a sum of weighted squared residuals; 1 while n <= 3.
double chi_square_scale(double weighted_sq_residuals, std::size_t n);

}  // namespace timerig::rig
