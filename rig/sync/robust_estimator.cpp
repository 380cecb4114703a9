#include "rig/sync/robust_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"
#include "rig/sync/offset_sample.hpp"

namespace timerig::rig {
namespace {

// A sample's error is uniform within +-excess/2 when both directions' queueing delays are alike:
// sigma = excess / (2 sqrt 3).
constexpr double kExcessToSigma = 0.28867513459481287;

double square(double v) { return v * v; }

}  // namespace

RobustEstimator::RobustEstimator(RobustConfig config) : config_(std::move(config)), delay_(config_.delay) {
  if (config_.windows.empty() || !std::is_sorted(config_.windows.begin(), config_.windows.end()) ||
      config_.windows.front() < 2) {
    throw BadInput("robust estimator: windows must be ascending sample counts >= 2");
  }
  reset();
}

void RobustEstimator::reset() {
  delay_.clear();
  samples_.clear();
  suspects_.clear();
  windows_.assign(config_.windows.size(), Window{});
  for (std::size_t i = 0; i < windows_.size(); ++i) {
    windows_[i].size = config_.windows[i];
  }
  chosen_ = windows_.size() - 1;
  steps_ = 0;
  delay_rejections_ = 0;
}

double RobustEstimator::sample_variance(Duration rtt) const {
  return square(static_cast<double>(config_.sigma_floor.count())) + square(kExcessToSigma * delay_.excess_ns(rtt));
}

RobustEstimator::Prediction RobustEstimator::predict(const Window& w, std::int64_t t_ns) const {
  const double x = static_cast<double>(t_ns - ref_t_ns_) * 1e-9;
  return {static_cast<double>(ref_y_ns_) + w.fit.at(x), w.fit.variance_at(x)};
}

double RobustEstimator::honesty(const Window& w) const {
  // One pseudo-observation at ratio 1 keeps the factor sane before predictions have been scored.
  return std::max(1.0, (w.ratio_num + 1.0) / (w.ratio_den + 1.0));
}

bool RobustEstimator::is_step_suspect(const Sample& s) const {
  const Window& w = windows_[chosen_];
  if (!w.valid || samples_.size() < config_.converge_min_samples) {
    return false;
  }
  const Prediction p = predict(w, s.mid_ns);
  const double bound = config_.step_sigmas * std::sqrt(p.variance * honesty(w) + sample_variance(s.rtt)) +
                       0.5 * delay_.excess_ns(s.rtt) + static_cast<double>(config_.step_floor.count());
  return std::abs(static_cast<double>(s.offset_ns) - p.offset_ns) > bound;
}

bool RobustEstimator::suspects_agree() const {
  // Agreeing with the first suspect at the drift the fit had: a step moves the offset, not the rate.
  const Sample& first = suspects_.front();
  const double rate = windows_[chosen_].fit.b * 1e-9;
  for (const Sample& s : suspects_) {
    const double expected = static_cast<double>(first.offset_ns) + rate * static_cast<double>(s.mid_ns - first.mid_ns);
    const double bound = config_.step_sigmas * std::sqrt(sample_variance(s.rtt) + sample_variance(first.rtt)) +
                         0.5 * (delay_.excess_ns(s.rtt) + delay_.excess_ns(first.rtt)) +
                         static_cast<double>(config_.step_floor.count());
    if (std::abs(static_cast<double>(s.offset_ns) - expected) > bound) {
      return false;
    }
  }
  return true;
}

bool RobustEstimator::add(const SyncExchange& exchange) {
  const Sample s{exchange.midpoint().ns(), offset_sample_ns(exchange), exchange.rtt()};
  delay_.observe(s.rtt);
  if (!delay_.accepts(s.rtt)) {
    ++delay_rejections_;
    return false;
  }
  if (is_step_suspect(s)) {
    suspects_.push_back(s);
    if (suspects_.size() >= config_.step_confirm) {
      if (suspects_agree()) {
        restart_from_suspects();
        return true;
      }
      suspects_.erase(suspects_.begin());  // the oldest suspect was a lone outlier
    }
    return false;
  }
  suspects_.clear();
  use(s);
  return true;
}

void RobustEstimator::restart_from_suspects() {
  const std::vector<Sample> replay = std::move(suspects_);
  suspects_.clear();
  samples_.clear();
  for (Window& w : windows_) {
    w = Window{.size = w.size};
  }
  chosen_ = windows_.size() - 1;
  ++steps_;
  for (const Sample& s : replay) {
    use(s);
  }
}

void RobustEstimator::use(const Sample& s) {
  score_windows(s);
  samples_.push_back(s);
  if (samples_.size() > config_.windows.back()) {
    samples_.pop_front();
  }
  refit();
}

void RobustEstimator::score_windows(const Sample& s) {
  const double keep = 1.0 - 1.0 / config_.score_memory;
  const double var_s = sample_variance(s.rtt);
  for (Window& w : windows_) {
    if (!w.valid) {
      continue;
    }
    const Prediction p = predict(w, s.mid_ns);
    const double e2 = square(static_cast<double>(s.offset_ns) - p.offset_ns);
    w.err_num = keep * w.err_num + e2 / var_s;
    w.err_den = keep * w.err_den + 1.0 / var_s;
    w.ratio_num = keep * w.ratio_num + e2 / (p.variance + var_s);
    w.ratio_den = keep * w.ratio_den + 1.0;
  }
}

void RobustEstimator::refit() {
  ref_t_ns_ = samples_.back().mid_ns;
  ref_y_ns_ = samples_.back().offset_ns;
  const double slope_prior_var = square(config_.rate_prior_ppm * 1e3);  // ppm -> ns/s

  // One sweep from the newest sample back, snapshotting the fit as each window fills.
  WeightedLineAccumulator acc;
  std::size_t next_window = 0;
  auto x_of = [this](const Sample& s) { return static_cast<double>(s.mid_ns - ref_t_ns_) * 1e-9; };
  auto y_of = [this](const Sample& s) { return static_cast<double>(s.offset_ns - ref_y_ns_); };
  for (std::size_t i = samples_.size(); i-- > 0 && next_window < windows_.size();) {
    const Sample& s = samples_[i];
    if (!delay_.accepts(s.rtt)) {
      continue;  // the delay window has learned since this sample was taken
    }
    acc.add(x_of(s), y_of(s), 1.0 / sample_variance(s.rtt));
    while (next_window < windows_.size() && acc.count() == windows_[next_window].size) {
      windows_[next_window].fit = acc.solve(slope_prior_var);
      windows_[next_window].oldest = i;
      windows_[next_window].valid = true;
      ++next_window;
    }
  }
  for (; next_window < windows_.size(); ++next_window) {
    windows_[next_window].fit = acc.solve(slope_prior_var);
    windows_[next_window].oldest = 0;
    windows_[next_window].valid = acc.count() > 0;
  }

  // Residuals per window for the chi-square scale.
  for (Window& w : windows_) {
    if (!w.valid) {
      continue;
    }
    double chi2 = 0;
    for (std::size_t i = samples_.size(); i-- > w.oldest;) {
      const Sample& s = samples_[i];
      if (delay_.accepts(s.rtt)) {
        chi2 += square(y_of(s) - w.fit.at(x_of(s))) / sample_variance(s.rtt);
      }
    }
    w.fit.scale = chi_square_scale(chi2, w.fit.n);
  }

  // Publish the window with the best recent one-step predictions; before any are scored, the
  // longest (which then holds every sample).
  chosen_ = windows_.size() - 1;
  double best = 0;
  bool any = false;
  for (std::size_t i = 0; i < windows_.size(); ++i) {
    const Window& w = windows_[i];
    if (w.valid && w.err_den > 0) {
      const double score = w.err_num / w.err_den;
      if (!any || score < best) {
        best = score;
        chosen_ = i;
        any = true;
      }
    }
  }
}

std::size_t RobustEstimator::window_in_use() const { return windows_[chosen_].size; }

SyncEstimate RobustEstimator::estimate(HostTime at) const {
  SyncEstimate e;
  const Window& w = windows_[chosen_];
  e.empty = samples_.empty() || !w.valid;
  if (e.empty) {
    return e;
  }
  const Prediction p = predict(w, at.ns());
  const double h = honesty(w);
  const double variance = p.variance * h + square(static_cast<double>(config_.asymmetry_sigma.count()));
  e.uncertainty = Duration{static_cast<std::int64_t>(std::llround(std::sqrt(variance)))};
  const double rate_sigma = std::sqrt(w.fit.scale * w.fit.var_b * h) * 1e-9;
  e.model = model_at(at, p.offset_ns, w.fit.b * 1e-9, e.uncertainty, rate_sigma);
  e.samples_used = w.fit.n;
  e.converged = samples_.size() >= config_.converge_min_samples && e.uncertainty <= config_.converge_sigma;
  return e;
}

}  // namespace timerig::rig
