#include "procedures/commission/fopdt_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include <Eigen/Dense>

#include "core/errors.hpp"
#include "procedures/commission/step_chain_model.hpp"

namespace timerig::procedures::commission {

namespace {

constexpr double kMinTau = 1e-4;

double median(std::vector<double> v) {
  if (v.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) {
    return *mid;
  }
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

double mid_time(const StepSample& s) { return 0.5 * (s.t_a + s.t_b); }

// The integral of the normalized response 1 - exp(-(t - L)/tau) from L to t, and its partials.
struct G {
  double g;        // integral
  double dg_dtau;  // partial by tau
  double dg_dl;    // partial by L
};
G integral_term(double t, double tau, double dead_time) {
  const double v = t - dead_time;
  if (v <= 0) {
    return {0, 0, 0};
  }
  const double e = std::exp(-v / tau);
  return {v - tau * (1 - e), -(1 - e) + e * v / tau, -(1 - e)};
}

// Model value and partials for one sample: by tau, L, y0, y1.
struct Eval {
  double y;
  double d_tau;
  double d_l;
  double d_y0;
  double d_y1;
};
Eval evaluate(const StepSample& s, const StepLevels& lv, double tau, double dead_time) {
  const double delta = lv.y1 - lv.y0;
  if (s.t_b > s.t_a) {
    const double w = s.t_b - s.t_a;
    const G gb = integral_term(s.t_b, tau, dead_time);
    const G ga = integral_term(s.t_a, tau, dead_time);
    const double frac = (gb.g - ga.g) / w;
    return {lv.y0 + delta * frac, delta * (gb.dg_dtau - ga.dg_dtau) / w, delta * (gb.dg_dl - ga.dg_dl) / w, 1 - frac,
            frac};
  }
  const double u = s.t_a - dead_time;
  if (u <= 0) {
    return {lv.y0, 0, 0, 1, 0};
  }
  const double e = std::exp(-u / tau);
  return {lv.y0 + delta * (1 - e), -delta * e * u / (tau * tau), -delta * e / tau, e, 1 - e};
}

std::optional<double> crossing_time(const StepData& st, const StepLevels& lv, double fraction) {
  const double delta = lv.y1 - lv.y0;
  if (std::abs(delta) <= 0) {
    return std::nullopt;
  }
  for (const auto& s : st.samples) {
    if (mid_time(s) > 0 && (s.value - lv.y0) / delta >= fraction) {
      return mid_time(s);
    }
  }
  return std::nullopt;
}

StepLevels step_levels(const StepData& st) {
  std::vector<double> before;
  std::vector<double> after;
  double t_end = 0;
  for (const auto& s : st.samples) {
    t_end = std::max(t_end, s.t_b);
  }
  for (const auto& s : st.samples) {
    if (s.t_b <= 0) {
      before.push_back(s.value);
    } else if (s.t_a >= 0.75 * t_end) {
      after.push_back(s.value);
    }
  }
  return {median(before), median(after)};
}

using Residuals = std::function<void(const Eigen::VectorXd&, Eigen::VectorXd&, Eigen::MatrixXd*)>;

constexpr double kZ95 = 1.959963984540054;
constexpr double kChi2Level95 = 3.841458820694124;  // chi-square, 1 degree of freedom, 95 %

struct Minimum {
  Eigen::VectorXd x;
  double cost = 0;
  int iterations = 0;
  bool converged = false;
};

void keep_in_bounds(Eigen::VectorXd& x) {
  x(kTauUpCol) = std::max(x(kTauUpCol), kMinTau);
  x(kTauDownCol) = std::max(x(kTauDownCol), kMinTau);
  x(kDeadTimeCol) = std::max(x(kDeadTimeCol), 0.0);
}

/// Levenberg-Marquardt from `x`; a `fixed` column (or -1) stays where it is.
Minimum minimize(const Residuals& f, Eigen::VectorXd x, int max_iterations, Eigen::Index fixed = -1) {
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  f(x, r, &jac);
  Minimum m;
  m.cost = r.squaredNorm();
  double lambda = 1e-3;
  for (m.iterations = 0; m.iterations < max_iterations; ++m.iterations) {
    Eigen::MatrixXd jtj = jac.transpose() * jac;
    Eigen::VectorXd jtr = jac.transpose() * r;
    if (fixed >= 0) {
      jtj.row(fixed).setZero();
      jtj.col(fixed).setZero();
      jtj(fixed, fixed) = 1.0;
      jtr(fixed) = 0.0;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = a.ldlt().solve(jtr);
      Eigen::VectorXd trial = x + step;
      keep_in_bounds(trial);
      Eigen::VectorXd r_trial;
      f(trial, r_trial, nullptr);
      const double c = r_trial.squaredNorm();
      if (c < m.cost) {
        const double gain = (m.cost - c) / std::max(m.cost, 1e-300);
        x = trial;
        m.cost = c;
        lambda = std::max(lambda / 3.0, 1e-12);
        improved = true;
        f(x, r, &jac);
        if (gain < 1e-12 || step.cwiseAbs().maxCoeff() < 1e-12) {
          m.converged = true;
        }
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved) {
      m.converged = true;  // no step lowers the cost: at the minimum to working precision
    }
    if (m.converged) {
      break;
    }
  }
  m.x = std::move(x);
  return m;
}

struct Interval {
  double low = 0;
  double high = 0;
};

/// The 95 % interval of parameter `k`: where the cost, minimised over every other parameter, stays
/// within chi-square(1) s^2 of the minimum. Each side is found by probing: the profile is close to a
/// parabola, so the next probe scales the last by sqrt(target / excess), kept inside the bracket
/// found so far. Sets `lower` (and stops) when a probe finds a lower minimum than `best`.
Interval profile_interval(const Residuals& f, const Minimum& best, Eigen::Index k, double n, int max_iterations,
                          std::optional<Minimum>& lower) {
  const auto p = static_cast<double>(best.x.size());
  const double s2 = best.cost / std::max(1.0, n - p);
  const double target = kChi2Level95 * s2;
  const double floor = k == kDeadTimeCol ? 0.0 : kMinTau;
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  f(best.x, r, &jac);
  const Eigen::MatrixXd jtj = jac.transpose() * jac;
  const double wald =
      std::sqrt(std::max(0.0, s2 * jtj.ldlt().solve(Eigen::MatrixXd::Identity(jtj.rows(), jtj.cols()))(k, k)));
  const double first = std::isfinite(wald) && wald > 1e-7 ? kZ95 * wald : 1e-4;
  Interval out{best.x(k), best.x(k)};
  for (const double side : {-1.0, 1.0}) {
    double inside = 0;
    double outside = INFINITY;
    double delta = first;
    std::optional<double> reach;
    Eigen::VectorXd warm = best.x;
    for (int probe = 0; probe < 12 && !reach; ++probe) {
      const bool at_floor = side < 0 && best.x(k) - delta <= floor;
      if (at_floor) {
        delta = best.x(k) - floor;
      }
      Eigen::VectorXd start = warm;
      start(k) = best.x(k) + side * delta;
      Minimum m = minimize(f, start, max_iterations, k);
      const double excess = m.cost - best.cost;
      if (excess < -1e-9 * std::max(best.cost, 1e-300)) {
        lower = minimize(f, m.x, max_iterations);
        return out;
      }
      if (std::abs(excess - target) < 0.05 * target || (at_floor && excess <= target)) {
        reach = delta;  // on the threshold, or the bound itself is inside: the interval reaches it
        break;
      }
      if (excess < target) {
        inside = delta;
        warm = m.x;
      } else {
        outside = delta;
      }
      double next = excess > 0 ? delta * std::sqrt(target / excess) : 2 * delta;
      if (!(next > inside && next < outside)) {
        next = std::isfinite(outside) ? 0.5 * (inside + outside) : 2 * std::max(inside, delta);
      }
      delta = next;
    }
    const double d = reach.value_or(std::isfinite(outside) ? 0.5 * (inside + outside) : inside);
    (side < 0 ? out.low : out.high) = best.x(k) + side * d;
  }
  return out;
}

}  // namespace

double fopdt_point(const StepLevels& lv, double tau, double dead_time, double t) {
  return evaluate({t, t, 0}, lv, tau, dead_time).y;
}

double fopdt_mean(const StepLevels& lv, double tau, double dead_time, double a, double b) {
  return evaluate({a, b, 0}, lv, tau, dead_time).y;
}

FopdtGuess initial_guess(const std::vector<StepData>& steps) {
  FopdtGuess g;
  std::vector<double> tau_up;
  std::vector<double> tau_down;
  std::vector<double> dead;
  for (const auto& st : steps) {
    const StepLevels lv = step_levels(st);
    g.levels.push_back(lv);
    if (!std::isfinite(lv.y0) || !std::isfinite(lv.y1)) {
      continue;
    }
    const auto t10 = crossing_time(st, lv, 0.10);
    const auto t63 = crossing_time(st, lv, 0.632);
    if (!t10 || !t63) {
      continue;
    }
    // For y = 1 - exp(-(t - L)/tau): t10 = L + 0.105 tau and t63 = L + tau.
    const double tau = std::max((*t63 - *t10) / (1.0 - 0.10536), kMinTau);
    (st.up ? tau_up : tau_down).push_back(tau);
    dead.push_back(std::max(0.0, *t10 - 0.10536 * tau));
  }
  if (tau_up.empty() || tau_down.empty()) {
    throw BadInput("step fit: needs at least one usable step up and one down (level before and after, a crossing)");
  }
  g.tau_up = median(tau_up);
  g.tau_down = median(tau_down);
  g.dead_time = median(dead);
  return g;
}

FopdtFit fit_fopdt(const std::vector<StepData>& steps, int max_iterations) {
  const FopdtGuess guess = initial_guess(steps);
  std::vector<StepData> usable;
  std::vector<StepLevels> start_levels;
  bool previous_used = false;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const bool use = std::isfinite(guess.levels[i].y0) && std::isfinite(guess.levels[i].y1);
    if (use) {
      usable.push_back(steps[i]);
      if (!previous_used) {
        usable.back().since_previous = 0;  // the step it followed is not in the fit: a new chain
      }
      start_levels.push_back(guess.levels[i]);
    }
    previous_used = use;
  }
  const ChainLayout layout = chain_layout(usable);
  const auto p = layout.parameters;
  if (layout.samples <= static_cast<std::size_t>(p)) {
    throw BadInput("step fit: fewer samples than parameters");
  }
  Eigen::VectorXd x(p);
  x(kTauUpCol) = std::max(guess.tau_up, 1e-3);
  x(kTauDownCol) = std::max(guess.tau_down, 1e-3);
  x(kDeadTimeCol) = guess.dead_time;
  for (std::size_t i = 0; i < usable.size(); ++i) {
    if (layout.y0_col[i] >= 0) {
      x(layout.y0_col[i]) = start_levels[i].y0;
    }
    x(layout.y1_col[i]) = start_levels[i].y1;
  }
  const Residuals residuals = [&](const Eigen::VectorXd& at, Eigen::VectorXd& r, Eigen::MatrixXd* jac) {
    chain_residuals(usable, layout, at, r, jac);
  };
  // Sparse telemetry can leave the crossing-time guess far off (a whole transient between two
  // samples reads as tau ~ 0): start from it and from a few time constants, keep the best.
  Minimum best = minimize(residuals, x, max_iterations);
  for (const double tau : {0.01, 0.04, 0.15}) {
    Eigen::VectorXd start = x;
    start(kTauUpCol) = tau;
    start(kTauDownCol) = tau;
    Minimum m = minimize(residuals, start, max_iterations);
    if (m.cost < best.cost) {
      best = std::move(m);
    }
  }
  FopdtFit fit;
  fit.iterations = best.iterations;
  fit.converged = best.converged;
  const auto n = static_cast<double>(layout.samples);
  // Intervals from the profile of the cost, which stays honest where the cost is far from a
  // parabola (a transient seen by few samples); a lower minimum found on the way restarts them.
  std::array<Interval, 3> intervals;
  for (int restart = 0; restart < 3; ++restart) {
    std::optional<Minimum> lower;
    for (const Eigen::Index k : {kTauUpCol, kTauDownCol, kDeadTimeCol}) {
      intervals[static_cast<std::size_t>(k)] = profile_interval(residuals, best, k, n, max_iterations, lower);
      if (lower) {
        break;
      }
    }
    if (!lower) {
      break;
    }
    best = std::move(*lower);
  }
  const auto est = [&](Eigen::Index k) {
    const Interval& iv = intervals[static_cast<std::size_t>(k)];
    return Estimate{best.x(k), (iv.high - iv.low) / (2 * kZ95), iv.low, iv.high};
  };
  fit.tau_up = est(kTauUpCol);
  fit.tau_down = est(kTauDownCol);
  fit.dead_time = est(kDeadTimeCol);
  fit.levels = chain_levels(usable, layout, best.x);
  fit.residual_rms = std::sqrt(best.cost / n);
  fit.samples = layout.samples;
  return fit;
}

NaiveEstimate naive_rise_time(const std::vector<StepData>& steps) {
  std::vector<double> up;
  std::vector<double> down;
  for (const auto& st : steps) {
    const StepLevels lv = step_levels(st);
    if (const auto t63 = crossing_time(st, lv, 0.632)) {
      (st.up ? up : down).push_back(*t63);
    }
  }
  return {median(up), median(down)};
}

}  // namespace timerig::procedures::commission
