#pragma once
// The only bridge between clock domains: an affine model with its uncertainty.
//
//   to(t) = to_ref + (t - from_ref) * (1 + rate)
//
// `rate` is the fractional frequency error of `To` against `From` (20 ppm = 20e-6). The model is
// anchored at a reference point so that the large epoch values never meet the small rate in one
// floating-point product: only the elapsed time since the anchor is scaled.

#include <cmath>
#include <cstdint>

#include "core/time/timestamp.hpp"

namespace timerig {

template <class From, class To>
class ClockModel {
 public:
  constexpr ClockModel() = default;
  ClockModel(Timestamp<From> from_ref, Timestamp<To> to_ref, double rate, Duration offset_sigma = Duration{0},
             double rate_sigma = 0.0)
      : from_ref_(from_ref), to_ref_(to_ref), rate_(rate), offset_sigma_(offset_sigma), rate_sigma_(rate_sigma) {}

  /// A model that says "To = From + offset" exactly: for domains known to be the same clock.
  static ClockModel with_offset(Duration offset) {
    return ClockModel(Timestamp<From>{}, Timestamp<To>::from_epoch(offset), 0.0);
  }

  [[nodiscard]] Timestamp<To> convert(Timestamp<From> t) const {
    const Duration elapsed = t - from_ref_;
    const auto scaled = static_cast<std::int64_t>(std::llround(static_cast<double>(elapsed.count()) * rate_));
    return to_ref_ + elapsed + Duration{scaled};
  }

  /// The inverse mapping, To -> From (exact inverse of the affine map up to rounding).
  [[nodiscard]] Timestamp<From> invert(Timestamp<To> t) const {
    const Duration elapsed = t - to_ref_;
    const double from_elapsed = static_cast<double>(elapsed.count()) / (1.0 + rate_);
    return from_ref_ + Duration{static_cast<std::int64_t>(std::llround(from_elapsed))};
  }

  /// One-sigma uncertainty of convert(t): the anchor's offset uncertainty grown by the rate's.
  [[nodiscard]] Duration uncertainty_at(Timestamp<From> t) const {
    const double dt = static_cast<double>((t - from_ref_).count());
    const double s0 = static_cast<double>(offset_sigma_.count());
    return Duration{static_cast<std::int64_t>(std::llround(std::sqrt(s0 * s0 + dt * dt * rate_sigma_ * rate_sigma_)))};
  }

  /// Offset To - From at time t (as a duration), the quantity a sync estimator publishes.
  [[nodiscard]] Duration offset_at(Timestamp<From> t) const { return convert(t).since_epoch() - t.since_epoch(); }

  [[nodiscard]] double rate() const { return rate_; }
  [[nodiscard]] double rate_ppm() const { return rate_ * 1e6; }
  [[nodiscard]] double rate_sigma() const { return rate_sigma_; }
  [[nodiscard]] Duration offset_sigma() const { return offset_sigma_; }
  [[nodiscard]] Timestamp<From> from_ref() const { return from_ref_; }
  [[nodiscard]] Timestamp<To> to_ref() const { return to_ref_; }

  /// The model of the opposite direction, To -> From.
  [[nodiscard]] ClockModel<To, From> inverse() const {
    return ClockModel<To, From>(to_ref_, from_ref_, 1.0 / (1.0 + rate_) - 1.0, offset_sigma_, rate_sigma_);
  }

 private:
  Timestamp<From> from_ref_{};
  Timestamp<To> to_ref_{};
  double rate_ = 0.0;
  Duration offset_sigma_{0};
  double rate_sigma_ = 0.0;
};

}  // namespace timerig
