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
//     counter), and the fit restarts from them.
//  4. Offset and drift: weighted line fits over the last 4, 8, ... 256 used samples; the window
//     whose one-step predictions have been best lately (linuxptp linreg's rule) is published.
//  5. Uncertainty: the fit's covariance, scaled up by its residuals' chi-square and by how much
//     worse its one-step predictions were than it claimed, so sigma stays honest under frequency
//     wander and misjudged delays; `converged` means that sigma is below `converge_sigma`.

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
  std::vector<std::size_t> windows{4, 8, 16, 32, 64, 128, 256};
  /// Samples over which window scores and the prediction-error ratio are averaged.
  double score_memory = 16;
  /// Sigma of a sample with no excess delay: stamping resolution and the rig's turnaround noise.
  Duration sigma_floor = microseconds(2);
  /// Prior sigma of the rig's frequency error (a crystal is well within this).
  double rate_prior_ppm = 200;
  /// Declared sigma of the unobservable path asymmetry, added to every published uncertainty.
  Duration asymmetry_sigma{0};
  /// Published as converged once the one-sigma uncertainty is at most this.
  Duration converge_sigma = microseconds(15);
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

  /// Diagnostics.
  [[nodiscard]] std::size_t steps_detected() const { return steps_; }
  [[nodiscard]] std::size_t delay_rejections() const { return delay_rejections_; }
  [[nodiscard]] std::size_t window_in_use() const;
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
    std::size_t oldest = 0;  // index into samples_ of the oldest sample the fit reached
    // Weighted mean of squared one-step prediction errors (the window choice) and mean of their
    // ratio to the claimed variance (the uncertainty's honesty factor).
    double err_num = 0, err_den = 0;
    double ratio_num = 0, ratio_den = 0;
  };
  struct Prediction {
    double offset_ns;
    double variance;
  };

  [[nodiscard]] double sample_variance(Duration rtt) const;
  [[nodiscard]] Prediction predict(const Window& w, std::int64_t t_ns) const;
  [[nodiscard]] double honesty(const Window& w) const;
  [[nodiscard]] bool is_step_suspect(const Sample& s) const;
  [[nodiscard]] bool suspects_agree() const;
  void use(const Sample& s);
  void score_windows(const Sample& s);
  void refit();
  void restart_from_suspects();

  RobustConfig config_;
  DelayFilter delay_;
  std::deque<Sample> samples_;  // newest at the back
  std::vector<Sample> suspects_;
  std::vector<Window> windows_;
  std::size_t chosen_ = 0;
  std::int64_t ref_t_ns_ = 0;  // fits are relative to the newest used sample
  std::int64_t ref_y_ns_ = 0;
  std::size_t steps_ = 0;
  std::size_t delay_rejections_ = 0;
};

}  // namespace timerig::rig
