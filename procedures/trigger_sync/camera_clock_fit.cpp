#include "procedures/trigger_sync/camera_clock_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/errors.hpp"
#include "core/stats/latency_histogram.hpp"

namespace timerig::procedures::trigger_sync {

CameraClockFit fit_camera_clock(const std::vector<StampPair>& pairs, double outlier_sigmas) {
  if (pairs.size() < 3) {
    throw BadInput("trigger-sync: " + std::to_string(pairs.size()) +
                   " matched frame(s); need at least 3 for a clock fit");
  }
  CameraClockFit fit;
  const std::size_t n = pairs.size();
  // Centre on the middle pair so that offset and drift are nearly uncorrelated, and keep the
  // epochs out of the floating-point products: x in seconds from the centre, y the offset change.
  const auto& mid = pairs[n / 2];
  fit.reference = mid.canonical;
  const std::int64_t offset0 = mid.camera.ns() - mid.canonical.ns();
  Eigen::VectorXd x(static_cast<Eigen::Index>(n));
  Eigen::VectorXd y(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    x(k) = to_seconds(pairs[i].canonical - mid.canonical);
    y(k) = static_cast<double>(pairs[i].camera.ns() - pairs[i].canonical.ns() - offset0);
  }
  fit.outlier.assign(n, false);
  Eigen::Vector2d beta = Eigen::Vector2d::Zero();
  double sigma = 0.0;
  // Refit until the outlier set settles (a few passes; the bound only guards against cycling), so
  // that the fit, its sigma and the outlier count all describe the same inliers.
  for (int pass = 0; pass < 10; ++pass) {
    std::vector<Eigen::Index> keep;
    for (std::size_t i = 0; i < n; ++i) {
      if (!fit.outlier[i]) {
        keep.push_back(static_cast<Eigen::Index>(i));
      }
    }
    Eigen::MatrixXd a(static_cast<Eigen::Index>(keep.size()), 2);
    Eigen::VectorXd b(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t r = 0; r < keep.size(); ++r) {
      const auto row = static_cast<Eigen::Index>(r);
      a(row, 0) = 1.0;
      a(row, 1) = x(keep[r]);
      b(row) = y(keep[r]);
    }
    beta = a.colPivHouseholderQr().solve(b);
    const Eigen::VectorXd all_res = y - (beta(0) + beta(1) * x.array()).matrix();
    fit.residuals_ns.assign(all_res.data(), all_res.data() + n);
    // Robust scale from the inliers' median absolute deviation.
    std::vector<double> abs_dev;
    for (const auto i : keep) {
      abs_dev.push_back(std::abs(all_res(i)));
    }
    const double mad_sigma = 1.4826 * stats::sample_quantile(abs_dev, 0.5);
    double ss = 0;
    for (const auto i : keep) {
      ss += all_res(i) * all_res(i);
    }
    sigma = std::sqrt(ss / std::max<double>(1.0, static_cast<double>(keep.size()) - 2.0));
    // Covariance of this pass's fit: sigma^2 (A^T A)^-1.
    const Eigen::Matrix2d cov = sigma * sigma * (a.transpose() * a).inverse();
    fit.offset_sigma_ns = std::sqrt(cov(0, 0));
    fit.drift_sigma_ppm = std::sqrt(cov(1, 1)) * 1e-3;
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const bool out = mad_sigma > 0 && std::abs(all_res(static_cast<Eigen::Index>(i))) > outlier_sigmas * mad_sigma;
      changed = changed || out != fit.outlier[i];
      fit.outlier[i] = out;
    }
    if (!changed) {
      break;
    }
  }
  fit.outliers = static_cast<std::size_t>(std::count(fit.outlier.begin(), fit.outlier.end(), true));
  fit.residual_rms_ns = sigma;
  fit.offset_ns = static_cast<double>(offset0) + beta(0);
  fit.drift_ppm = beta(1) * 1e-3;  // ns per s -> ppm
  fit.model = ClockModel<domain::Host, domain::Camera>(
      fit.reference, CameraTime::from_ns(fit.reference.ns() + std::llround(fit.offset_ns)), fit.drift_ppm * 1e-6,
      Duration{std::llround(fit.offset_sigma_ns)}, fit.drift_sigma_ppm * 1e-6);
  return fit;
}

}  // namespace timerig::procedures::trigger_sync
