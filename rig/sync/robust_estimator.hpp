#pragma once
// The rig's clock-sync estimator: rig time against canonical host time from ping-pong exchanges.
//
// Per exchange, in the manner of linuxptp's servos and chrony's sample filter:
//  1. Delay test (DelayFilter): an RTT too far above the running minimum, measured in spreads of the
//     RTT above it, is a spike and is not used.
//  2. Weighting: a sample's error is at most half its RTT in excess of the path's minimum, so its
//     sigma is taken as that excess over 2*sqrt(3) (uniform within the bound); the lowest-delay
//     samples dominate every fit.
//  3. Step test: a sample far outside the current prediction is held back; `step_confirm` of them
//     in a row that agree with each other mean the rig's clock stepped (a reset restarts its
//     counter), and the fit restarts from them. Three times as many suspects in a row that never
//     agree mean the fit has lost the clock altogether: it restarts cold from them.
//  4. Offset and drift: weighted line fits over the last 8, 16, ... 128 used samples. A longer
//     window averages more noise away but lags a wandering frequency; whether it lags is tested
//     directly: its value at the newest sample must agree with every shorter window's within
//     `consistency_sigmas` of their difference's sigma (for nested least-squares fits of a right
//     model, var(short - long) = var(short) - var(long)). The longest window that passes is
//     published, so a steady clock earns the longest window and a wandering one a shorter one.
//  5. Uncertainty: the fit's covariance, scaled by its residuals' chi-square and by its honesty
//     (how much worse than claimed its one-step predictions of the following samples were), plus
//     the part of its disagreement with shorter windows (of 16 points or more) beyond what their
//     noise explains (lag), plus its disagreement with the fit of its own faster half (a path
//     whose queueing falls on one direction more than the other biases the slower samples; the
//     faster ones less so), plus the declared path asymmetry. `converged` means that sigma is at most
//     `converge_sigma` (once converged: at most `release_factor` times that) and no step is pending.
//  After a step the rig's frequency is assumed unchanged (same crystal): the old drift becomes the
//  slope prior of the new fit, so re-convergence is quicker than a cold start; the prior is dropped
//  as soon as the data alone disagree with it, and once the longest window has refilled.

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "rig/sync/clock_sync_estimator.hpp"
#include "rig/sync/delay_filter.hpp"
#include "rig/sync/weighted_line_fit.hpp"

namespace timerig::rig {

struct RobustConfig {
  DelayFilterConfig delay;
  /// Candidate fit windows in used samples, ascending.
  std::vector<std::size_t> windows{8, 16, 32, 64, 128, 256, 512};
  /// A window disagreeing with a shorter one by more than this many sigmas lags the clock.
  double consistency_sigmas = 3;
  /// Samples over which each window's honesty is averaged.
  double score_memory = 32;
  /// Sigma of a sample with no excess delay: stamping resolution and the rig's turnaround noise.
  Duration sigma_floor = microseconds(2);
  /// Prior sigma of the rig's frequency error (a crystal is well within this).
  double rate_prior_ppm = 200;
  /// Prior sigma of the frequency after a step, around the frequency before it.
  double rate_prior_after_step_ppm = 5;
  /// Declared sigma of the unobservable path asymmetry, added to every published uncertainty.
  Duration asymmetry_sigma{0};
  /// Published as converged once the one-sigma uncertainty is at most this.
  Duration converge_sigma = microseconds(15);
  /// Once converged, the flag is released only when sigma exceeds converge_sigma * release_factor.
  double release_factor = 1.3;
  std::size_t converge_min_samples = 8;
  /// A sample beyond this many predicted sigmas (plus half its excess delay and the floor) is
  /// suspect; `step_confirm` agreeing suspects in a row are a step.
  double step_sigmas = 6;
  Duration step_floor = microseconds(200);
  std::size_t step_confirm = 3;
};

class RobustEstimator final : public ClockSyncEstimator {
 public:
  explicit RobustEstimator(RobustConfig config = {});

  [[nodiscard]] std::string_view name() const override { return "robust"; }
  bool add(const SyncExchange& exchange) override;
  [[nodiscard]] SyncEstimate estimate(HostTime at) const override;
  void reset() override;
  void set_convergence_threshold(Duration sigma) override { config_.converge_sigma = sigma; }

  /// Diagnostics.
  [[nodiscard]] std::size_t steps_detected() const { return steps_; }
  /// Restarts from scratch after 3 * step_confirm suspects in a row that did not agree on a step.
  [[nodiscard]] std::size_t cold_restarts() const { return cold_restarts_; }
  [[nodiscard]] std::size_t delay_rejections() const { return delay_rejections_; }
  [[nodiscard]] std::size_t window_in_use() const;
  /// How much worse than claimed the published window's one-step predictions were (>= 1).
  [[nodiscard]] double honesty_in_use() const { return honesty(windows_[chosen_]); }
  /// The published fit's residual chi-square scale (>= 1).
  [[nodiscard]] double chi_square_in_use() const { return windows_[chosen_].fit.scale; }
  [[nodiscard]] const DelayFilter& delay_filter() const { return delay_; }

 private:
  struct Sample {
    std::int64_t mid_ns;
    std::int64_t offset_ns;
    Duration rtt;
  };
  struct Window {
    std::size_t size = 0;
    LineFit fit;
    bool valid = false;
    // Honesty = excess_num / excess_den: the squared one-step prediction errors less the samples'
    // own variance, over the variance the fit claimed, each term weighted by the inverse variance
    // of its squared error so that the low-delay samples, which see the fit clearly, dominate.
    double excess_num = 0, excess_den = 0;
    // Running mean of (disagreement with the next shorter window)^2 less its noise variance: how
    // far this window lags on average, which the disagreement of one moment may hide.
    double lag_mean_sq = 0;
    double lag_weight = 0;  // the running mean's total weight (it starts from nothing)
    double span_s = 0;      // time from the window's oldest point to its newest
  };
  struct Point {
    double x;  // s since the newest sample
    double y;  // ns relative to the newest sample's offset
    double w;  // 1 / sample variance
  };
  struct Prediction {
    double offset_ns;
    double variance;
  };

  [[nodiscard]] double sample_variance(Duration rtt) const;
  [[nodiscard]] Prediction predict(const Window& w, std::int64_t t_ns) const;
  [[nodiscard]] double honesty(const Window& w) const;
  [[nodiscard]] bool consistent_with_shorter(std::size_t index) const;
  [[nodiscard]] double lag_variance(std::size_t index) const;
  void track_lag();
  void track_delay_bias();
  [[nodiscard]] bool is_step_suspect(const Sample& s) const;
  [[nodiscard]] bool latest_suspects_agree() const;
  void use(const Sample& s);
  void score_windows(const Sample& s);
  void refit();
  void restart_after_step();
  void restart_cold();
  void restart_from(const std::vector<Sample>& replay, double rate_prior_ns_per_s, double rate_prior_sigma_ppm,
                    bool warm);
  [[nodiscard]] bool warm_prior_holds(const WeightedLineAccumulator& all) const;
  [[nodiscard]] bool converged_at(Duration uncertainty) const;
  void update_latch();

  RobustConfig config_;
  DelayFilter delay_;
  std::deque<Sample> samples_;  // newest at the back
  std::vector<Sample> suspects_;
  std::vector<Point> points_;  // scratch of refit(), kept to avoid reallocating
  std::vector<Window> windows_;
  std::size_t chosen_ = 0;
  std::int64_t ref_t_ns_ = 0;  // fits are relative to the newest used sample
  std::int64_t ref_y_ns_ = 0;
  double lag_variance_ = 0;   // ns^2, of the published window
  double bias_variance_ = 0;  // ns^2, of the published window (delay-class disagreement)
  double bias_mean_sq_ = 0;   // running mean of that disagreement, and its weight
  double bias_weight_ = 0;
  std::vector<double> scratch_weights_;
  bool warm_prior_ = false;      // the slope prior is the drift from before a step
  bool latched_ = false;         // converged as of the newest used sample (for the hysteresis)
  double slope_prior_mean_ = 0;  // ns/s
  double slope_prior_var_ = 0;   // (ns/s)^2
  std::size_t steps_ = 0;
  std::size_t cold_restarts_ = 0;
  std::size_t delay_rejections_ = 0;
};

}  // namespace timerig::rig
