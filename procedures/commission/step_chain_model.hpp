#pragma once
// The first-order-plus-dead-time response of one motor to a chain of throttle steps, each taken
// while the motor may still be settling from the one before (a slow motor, a short hold):
//
//   the speed heads for the step's level y1_i from wherever it is when the new command takes
//   effect, L after the command:  y(t) = y1_i + (s_i - y1_i) exp(-(t - L) / tau_i)  for t >= L,
//   and until then it keeps following the previous step's curve. s_i, the speed at the switch,
//   follows from the previous step: s_i = y1_{i-1} + (s_{i-1} - y1_{i-1}) exp(-D_i / tau_{i-1}),
//   D_i = the time between the two commands. A chain starts settled at its level y0.
//
// Modelling the tail of the previous step matters: a step taken before the motor settled looks
// like a later onset (the speed still drifts the other way), which biases the dead time up by
// a fraction of tau, growing with tau / hold.
//
// Parameters: [tau_up, tau_down, L, then per step its level y1 and, for a step that starts a
// chain, its level before y0]. Observations are point samples or means over an interval (a
// tachometer revolution), each with its closed form and analytic partial derivatives.

#include <vector>

#include <Eigen/Dense>

#include "procedures/commission/fopdt_fit.hpp"

namespace timerig::procedures::commission {

struct ChainLayout {
  std::vector<Eigen::Index> y1_col;  ///< per step
  std::vector<Eigen::Index> y0_col;  ///< per step; -1 when the step continues the previous one's curve
  Eigen::Index parameters = 3;
  std::size_t samples = 0;
};

inline constexpr Eigen::Index kTauUpCol = 0;
inline constexpr Eigen::Index kTauDownCol = 1;
inline constexpr Eigen::Index kDeadTimeCol = 2;

/// A step continues the chain when it says how long after the previous step's command it came.
ChainLayout chain_layout(const std::vector<StepData>& steps);

/// Residuals (sample - model) at `x` and, when asked, the model's Jacobian (one row per sample).
void chain_residuals(const std::vector<StepData>& steps, const ChainLayout& layout, const Eigen::VectorXd& x,
                     Eigen::VectorXd& r, Eigen::MatrixXd* jac);

/// Each step's speed when its command took effect (s_i) and its final level (y1_i) at `x`.
std::vector<StepLevels> chain_levels(const std::vector<StepData>& steps, const ChainLayout& layout,
                                     const Eigen::VectorXd& x);

}  // namespace timerig::procedures::commission
