#pragma once
// Identification of a first-order-plus-dead-time actuator from a series of steps.
//
// Each step i starts from level y0_i at t = 0 (the instant the command was on the wire) and heads
// for y1_i; after the dead time L the response is
//
//   y(t) = y0 + (y1 - y0) * (1 - exp(-(t - L) / tau))      tau = tau_up or tau_down by direction.
//
// A step taken straight after another (`since_previous`) starts from wherever the motor was on
// the previous step's curve, which it keeps following until L (step_chain_model.hpp).
//
// Observations are either point samples (ESC telemetry: the value true at one instant) or means
// over an interval (a tachometer's revolution time is the mean speed between two edges), each with
// its closed form. tau_up, tau_down and L are shared by all steps; the levels are per step. The
// fit is Levenberg-Marquardt on the analytic Jacobian from a robust initial guess (medians of
// per-step 10 %/63 % crossing times) and from a few time constants (sparse telemetry can leave the
// guess far off); the 95 % intervals of tau_up, tau_down and L come from the profile of the cost
// (where it stays within chi-square(1) s^2 of its minimum, the other parameters refitted), which
// matches the covariance s^2 (J^T J)^-1 where the cost is a parabola and stays honest where a
// transient is seen by few samples.

#include <cstddef>
#include <optional>
#include <vector>

namespace timerig::procedures::commission {

struct StepSample {
  double t_a = 0;    ///< seconds since the step's command; interval start (== t_b for a point)
  double t_b = 0;    ///< interval end
  double value = 0;  ///< the point value, or the mean over [t_a, t_b]
};

struct StepData {
  bool up = true;
  std::vector<StepSample> samples;  ///< a little before t = 0 (the level before) and after
  /// Seconds from the previous step's command when this step came straight after it (the motor
  /// may still be settling from it); 0 when the motor was settled at its level before.
  double since_previous = 0;
};

struct Estimate {
  double value = 0;
  double sigma = 0;  ///< one sigma (the 95 % interval's width / 3.92)
  /// The 95 % interval when it is not value +- 1.96 sigma (a profile interval is not symmetric).
  std::optional<double> low;
  std::optional<double> high;
  [[nodiscard]] double ci95_low() const { return low.value_or(value - 1.959964 * sigma); }
  [[nodiscard]] double ci95_high() const { return high.value_or(value + 1.959964 * sigma); }
};

struct StepLevels {
  double y0 = 0;
  double y1 = 0;
};

struct FopdtFit {
  Estimate tau_up;     ///< seconds
  Estimate tau_down;   ///< seconds
  Estimate dead_time;  ///< seconds
  std::vector<StepLevels> levels;
  double residual_rms = 0;  ///< in the samples' unit
  std::size_t samples = 0;
  int iterations = 0;
  bool converged = false;
};

struct FopdtGuess {
  double tau_up = 0;
  double tau_down = 0;
  double dead_time = 0;
  std::vector<StepLevels> levels;
};

/// y(t) of one step (a point sample).
double fopdt_point(const StepLevels& lv, double tau, double dead_time, double t);
/// Mean of y over [a, b] (b > a).
double fopdt_mean(const StepLevels& lv, double tau, double dead_time, double a, double b);

/// Medians of per-step levels and crossing times: the fit's starting point, and on its own the
/// estimate a rise-time reading gives. Throws BadInput when a direction has no usable step.
FopdtGuess initial_guess(const std::vector<StepData>& steps);

/// Fits every step jointly. Needs at least one usable step in each direction.
FopdtFit fit_fopdt(const std::vector<StepData>& steps, int max_iterations = 100);

/// The textbook reading: tau = time from the command to 63.2 % of the change, per step, median
/// over the steps of each direction (dead time and sample-and-hold folded into tau).
struct NaiveEstimate {
  double tau_up = 0;
  double tau_down = 0;
};
NaiveEstimate naive_rise_time(const std::vector<StepData>& steps);

}  // namespace timerig::procedures::commission
