#pragma once
// Least-squares fit of a camera's embedded clock against canonical time from (canonical, camera)
// stamp pairs of the same instants: camera = c_ref + (t - t_ref) * (1 + drift) + residual.
// Solved with Eigen (QR on the centred design matrix); residuals beyond `outlier_sigmas` robust
// sigmas (MAD) are reported as outliers and the fit is repeated without them.

#include <cstddef>
#include <vector>

#include "core/time/clock_model.hpp"

namespace timerig::procedures::trigger_sync {

struct StampPair {
  HostTime canonical;
  CameraTime camera;
  Duration canonical_sigma{0};
};

struct CameraClockFit {
  ClockModel<domain::Host, domain::Camera> model;  ///< host -> camera
  double offset_ns = 0.0;                          ///< camera - canonical at the reference (centre) time
  double offset_sigma_ns = 0.0;
  double drift_ppm = 0.0;
  double drift_sigma_ppm = 0.0;
  HostTime reference;
  std::vector<double> residuals_ns;  ///< per pair (outliers included), same order as the input
  std::vector<bool> outlier;
  std::size_t outliers = 0;
  double residual_rms_ns = 0.0;  ///< of the inliers
};

/// Needs at least 3 pairs; throws BadInput otherwise.
CameraClockFit fit_camera_clock(const std::vector<StampPair>& pairs, double outlier_sigmas = 6.0);

}  // namespace timerig::procedures::trigger_sync
