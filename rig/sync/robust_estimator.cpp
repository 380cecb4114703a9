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
// Points a fit needs before its predictions are scored.
constexpr std::size_t kMinScoredFit = 4;
// Suspects in a row, in units of step_confirm, after which the fit is abandoned as lost.
constexpr std::size_t kLostTrackFactor = 3;
// Fewest points of a shorter window whose disagreement counts as evidence of lag.
constexpr std::size_t kMinLagWitness = 16;
// A frequency that walks at random makes a line fit lag, in offset at its newest point and in rate.
// For least squares over a random walk of frequency (by simulation): the offset lag's variance is
// 1.6 times that of the fit's disagreement with the fit over the newer half of its window, and
// the rate lag's variance 39 times the offset lag's over the window's span squared.
constexpr double kOffsetLagPerDisagreement = 1.6;
constexpr double kRateLagPerOffsetLag = 39.2;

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
  lag_variance_ = 0;
  bias_variance_ = 0;
  bias_mean_sq_ = 0;
  bias_weight_ = 0;
  latched_ = false;
  warm_prior_ = false;
  slope_prior_mean_ = 0;
  slope_prior_var_ = square(config_.rate_prior_ppm * 1e3);  // ppm -> ns/s
  steps_ = 0;
  cold_restarts_ = 0;
  delay_rejections_ = 0;
}

double RobustEstimator::sample_variance(Duration rtt) const {
  // The true excess is the observed one plus the window minimum's random gap: E[S^2] = (mean)^2 + sd^2.
  return square(static_cast<double>(config_.sigma_floor.count())) +
         square(kExcessToSigma) * (square(delay_.excess_ns(rtt)) + square(delay_.min_gap_sd_ns()));
}

RobustEstimator::Prediction RobustEstimator::predict(const Window& w, std::int64_t t_ns) const {
  const double x = static_cast<double>(t_ns - ref_t_ns_) * 1e-9;
  return {static_cast<double>(ref_y_ns_) + w.fit.at(x), w.fit.variance_at(x)};
}

double RobustEstimator::honesty(const Window& w) const {
  return w.excess_den > 0 ? std::max(1.0, w.excess_num / w.excess_den) : 1.0;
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

bool RobustEstimator::latest_suspects_agree() const {
  // The last `step_confirm` suspects agree with the first of them at the drift the fit had: a
  // step moves the offset, not the rate. (An earlier suspect may have been a lone outlier.)
  const auto begin = suspects_.end() - static_cast<std::ptrdiff_t>(config_.step_confirm);
  const Sample& first = *begin;
  const double rate = windows_[chosen_].fit.b * 1e-9;
  for (auto it = begin; it != suspects_.end(); ++it) {
    const Sample& s = *it;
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
  if (s.rtt <= Duration{0}) {
    // Impossible on a real link: stamps from two counter epochs (a reset between T2 and T3) or
    // corrupt data. It must not become the minimum every later exchange is judged against.
    ++delay_rejections_;
    return false;
  }
  delay_.observe(s.rtt);
  if (!delay_.accepts(s.rtt)) {
    ++delay_rejections_;
    return false;
  }
  if (is_step_suspect(s)) {
    suspects_.push_back(s);
    if (suspects_.size() >= config_.step_confirm && latest_suspects_agree()) {
      restart_after_step();
      update_latch();
      return true;
    }
    if (suspects_.size() >= kLostTrackFactor * config_.step_confirm) {
      // Mispredicting for this long without the suspects agreeing on a step: the clock is not
      // the one the fit describes (say, another board at another frequency). Start cold from them.
      restart_cold();
      update_latch();
      return true;
    }
    return false;
  }
  suspects_.clear();
  use(s);
  update_latch();
  return true;
}

bool RobustEstimator::converged_at(Duration uncertainty) const {
  if (!suspects_.empty() || samples_.size() < config_.converge_min_samples) {
    return false;
  }
  // Hysteresis: once published as converged, the flag holds until sigma exceeds the gate by the
  // release factor, so a sigma hovering at the gate does not make it flicker.
  const double gate = static_cast<double>(config_.converge_sigma.count()) * (latched_ ? config_.release_factor : 1.0);
  return static_cast<double>(uncertainty.count()) <= gate;
}

void RobustEstimator::update_latch() {
  latched_ = !samples_.empty() && estimate(HostTime::from_ns(samples_.back().mid_ns)).converged;
}

void RobustEstimator::restart_after_step() {
  // Same crystal, new epoch: keep the drift as the new fit's prior and replay the agreeing suspects.
  const double rate_before_step_ns_per_s = windows_[chosen_].fit.b;
  const std::vector<Sample> replay(suspects_.end() - static_cast<std::ptrdiff_t>(config_.step_confirm),
                                   suspects_.end());
  restart_from(replay, rate_before_step_ns_per_s, config_.rate_prior_after_step_ppm, true);
  ++steps_;
}

void RobustEstimator::restart_cold() {
  const std::vector<Sample> replay = suspects_;
  restart_from(replay, 0.0, config_.rate_prior_ppm, false);
  ++cold_restarts_;
}

void RobustEstimator::restart_from(const std::vector<Sample>& replay, double rate_prior_ns_per_s,
                                   double rate_prior_sigma_ppm, bool warm) {
  suspects_.clear();
  latched_ = false;
  warm_prior_ = warm;
  samples_.clear();
  for (Window& w : windows_) {
    w = Window{.size = w.size};
  }
  chosen_ = windows_.size() - 1;
  slope_prior_mean_ = rate_prior_ns_per_s;
  slope_prior_var_ = square(rate_prior_sigma_ppm * 1e3);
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
  // Before the delay window has its warm-up, sample variances are guesses and a fit of a few
  // points predicts from its prior: scoring those would teach the honesty factor about neither.
  if (delay_.count() < config_.delay.warmup) {
    return;
  }
  for (Window& w : windows_) {
    if (!w.valid || w.fit.n < kMinScoredFit) {
      continue;
    }
    const Prediction p = predict(w, s.mid_ns);
    const double e2 = square(static_cast<double>(s.offset_ns) - p.offset_ns);
    const double u = 1.0 / square(p.variance + var_s);
    w.excess_num = keep * w.excess_num + u * (e2 - var_s);
    w.excess_den = keep * w.excess_den + u * p.variance;
  }
}

void RobustEstimator::refit() {
  ref_t_ns_ = samples_.back().mid_ns;
  ref_y_ns_ = samples_.back().offset_ns;

  // The samples that pass today's delay test (the window has learned since older ones were
  // taken), newest first, with their weights under today's delay statistics.
  points_.clear();
  for (std::size_t i = samples_.size(); i-- > 0;) {
    const Sample& s = samples_[i];
    if (delay_.accepts(s.rtt)) {
      points_.push_back({static_cast<double>(s.mid_ns - ref_t_ns_) * 1e-9, static_cast<double>(s.offset_ns - ref_y_ns_),
                         1.0 / sample_variance(s.rtt)});
    }
  }

  // One sweep from the newest point back, snapshotting the fit as each window fills.
  WeightedLineAccumulator acc;
  std::size_t next_window = 0;
  for (const Point& pt : points_) {
    acc.add(pt.x, pt.y, pt.w);
    while (next_window < windows_.size() && acc.count() == windows_[next_window].size) {
      windows_[next_window].fit = acc.solve(slope_prior_mean_, slope_prior_var_);
      windows_[next_window].valid = true;
      windows_[next_window].span_s = -pt.x;
      ++next_window;
    }
    if (next_window == windows_.size()) {
      break;
    }
  }
  for (; next_window < windows_.size(); ++next_window) {
    windows_[next_window].fit = acc.solve(slope_prior_mean_, slope_prior_var_);
    windows_[next_window].valid = acc.count() > 0;
    windows_[next_window].span_s = acc.count() > 0 ? -points_[acc.count() - 1].x : 0.0;
  }
  if (warm_prior_ && !warm_prior_holds(acc)) {
    warm_prior_ = false;
    slope_prior_mean_ = 0;
    slope_prior_var_ = square(config_.rate_prior_ppm * 1e3);
    refit();
    return;
  }

  // Residuals per window for the chi-square scale.
  for (Window& w : windows_) {
    if (!w.valid) {
      continue;
    }
    double chi2 = 0;
    for (std::size_t i = 0; i < w.fit.n; ++i) {
      chi2 += square(points_[i].y - w.fit.at(points_[i].x)) * points_[i].w;
    }
    w.fit.scale = chi_square_scale(chi2, w.fit.n);
  }

  track_lag();

  // Publish the longest window that agrees with every shorter one (the shortest always qualifies).
  chosen_ = 0;
  for (std::size_t i = 1; i < windows_.size(); ++i) {
    if (windows_[i].valid && consistent_with_shorter(i)) {
      chosen_ = i;
    }
  }
  lag_variance_ = lag_variance(chosen_);
  track_delay_bias();
}

void RobustEstimator::track_delay_bias() {
  // A sample's error is within half its excess delay, but not necessarily centred: when the
  // queueing falls on one direction (a host that deschedules the reply's reader), the slower
  // samples all lean one way and no amount of averaging removes it. The faster half of the window
  // leans less: its fit's disagreement with the whole window's, beyond their noise, is that bias.
  const Window& w = windows_[chosen_];
  bias_variance_ = 0;
  if (!w.valid || w.fit.n < 2 * kMinLagWitness) {
    return;
  }
  scratch_weights_.clear();
  for (std::size_t i = 0; i < w.fit.n; ++i) {
    scratch_weights_.push_back(points_[i].w);
  }
  const auto mid = scratch_weights_.begin() + static_cast<std::ptrdiff_t>(scratch_weights_.size() / 2);
  std::nth_element(scratch_weights_.begin(), mid, scratch_weights_.end());
  const double median_weight = *mid;
  WeightedLineAccumulator fast;
  for (std::size_t i = 0; i < w.fit.n; ++i) {
    if (points_[i].w >= median_weight) {
      fast.add(points_[i].x, points_[i].y, points_[i].w);
    }
  }
  if (fast.count() >= w.fit.n) {
    return;  // all alike: nothing to compare
  }
  LineFit f = fast.solve(slope_prior_mean_, slope_prior_var_);
  f.scale = w.fit.scale;
  const double diff = f.at(0) - w.fit.at(0);
  const double diff_var = std::max(f.variance_at(0) - w.fit.variance_at(0), 0.0);
  const double keep = 1.0 - 1.0 / static_cast<double>(w.size);
  bias_mean_sq_ = keep * bias_mean_sq_ + (diff * diff - diff_var);
  bias_weight_ = keep * bias_weight_ + 1.0;
  bias_variance_ = std::max({0.0, diff * diff - 4.0 * diff_var, bias_mean_sq_ / bias_weight_});
}

void RobustEstimator::track_lag() {
  // A wandering frequency makes a long window lag by an amount that comes and goes; averaged over
  // the window's own length, the squared disagreement with a shorter window, less what their noise
  // explains, estimates the lag's variance.
  for (std::size_t i = 1; i < windows_.size(); ++i) {
    Window& longer = windows_[i];
    // The witness is the longest shorter window with fewer points (until the samples fill them,
    // longer windows hold the same points as a shorter one, and the same fit).
    std::size_t j = i;
    while (j > 0 && windows_[j - 1].valid && windows_[j - 1].fit.n >= longer.fit.n) {
      --j;
    }
    if (!longer.valid || j == 0 || !windows_[j - 1].valid || windows_[j - 1].fit.n < kMinLagWitness) {
      continue;
    }
    const Window& shorter = windows_[j - 1];
    const double diff = shorter.fit.at(0) - longer.fit.at(0);
    const double diff_var = std::max(shorter.fit.variance_at(0) - longer.fit.variance_at(0), 0.0);
    // Weighted running sums over about the window's own length, normalised by their weight so
    // that a young estimator's mean is not pulled towards zero.
    const double keep = 1.0 - 1.0 / static_cast<double>(longer.size);
    longer.lag_mean_sq = keep * longer.lag_mean_sq + (diff * diff - diff_var);
    longer.lag_weight = keep * longer.lag_weight + 1.0;
  }
}

double RobustEstimator::lag_variance(std::size_t index) const {
  // How far the published window's value sits from the shorter windows' beyond what their noise
  // explains: evidence of lag that its own covariance does not know about.
  const Window& longer = windows_[index];
  double lag = 0;
  for (std::size_t j = 0; j < index; ++j) {
    const Window& shorter = windows_[j];
    if (!shorter.valid || shorter.fit.n >= longer.fit.n) {
      continue;
    }
    if (shorter.fit.n < kMinLagWitness) {
      continue;
    }
    const double diff = shorter.fit.at(0) - longer.fit.at(0);
    const double diff_var = std::max(shorter.fit.variance_at(0) - longer.fit.variance_at(0), 0.0);
    // Beyond two sigmas of the difference: below that the short windows' own noise dominates.
    lag = std::max(lag, diff * diff - 4.0 * diff_var);
  }
  return longer.lag_weight > 0 ? std::max(lag, kOffsetLagPerDisagreement * longer.lag_mean_sq / longer.lag_weight)
                               : lag;
}

bool RobustEstimator::warm_prior_holds(const WeightedLineAccumulator& all) const {
  // The drift carried over a step is a prior until the data can judge it: once the longest window
  // is refilled it has nothing left to add, and if the data alone disagree with it, it was wrong
  // (another board, another frequency) and must not keep pulling every fit.
  if (samples_.size() >= config_.windows.back()) {
    return false;
  }
  const LineFit data_only = all.solve(0.0, square(config_.rate_prior_ppm * 1e3));
  const double gap = data_only.b - slope_prior_mean_;
  return gap * gap <= square(config_.consistency_sigmas) * (data_only.var_b + slope_prior_var_);
}

bool RobustEstimator::consistent_with_shorter(std::size_t index) const {
  const Window& longer = windows_[index];
  for (std::size_t j = 0; j < index; ++j) {
    const Window& shorter = windows_[j];
    if (!shorter.valid || shorter.fit.n >= longer.fit.n) {
      continue;  // the same samples: nothing to compare
    }
    const double diff = shorter.fit.at(0) - longer.fit.at(0);
    const double diff_var = std::max(shorter.fit.variance_at(0) - longer.fit.variance_at(0), 0.0);
    if (diff * diff > square(config_.consistency_sigmas) * diff_var) {
      return false;
    }
  }
  return true;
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
  const double variance =
      p.variance * h + lag_variance_ + bias_variance_ + square(static_cast<double>(config_.asymmetry_sigma.count()));
  e.uncertainty = Duration{static_cast<std::int64_t>(std::llround(std::sqrt(variance)))};
  double rate_lag = w.span_s > 0 ? kRateLagPerOffsetLag * lag_variance_ / (w.span_s * w.span_s) : 0.0;
  // And the rate's own disagreement with shorter windows', beyond two sigmas of it.
  for (std::size_t j = 0; j < chosen_; ++j) {
    const Window& shorter = windows_[j];
    if (shorter.valid && shorter.fit.n < w.fit.n && shorter.fit.n >= kMinLagWitness) {
      const double diff = shorter.fit.b - w.fit.b;
      const double diff_var = std::max(shorter.fit.scale * shorter.fit.var_b - w.fit.scale * w.fit.var_b, 0.0);
      rate_lag = std::max(rate_lag, diff * diff - 4.0 * diff_var);
    }
  }
  const double rate_sigma = std::sqrt(w.fit.scale * w.fit.var_b * h + rate_lag) * 1e-9;
  e.model = model_at(at, p.offset_ns, w.fit.b * 1e-9, e.uncertainty, rate_sigma);
  e.samples_used = w.fit.n;
  e.converged = converged_at(e.uncertainty);
  return e;
}

}  // namespace timerig::rig
