#include "procedures/commission/fopdt_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Dense>

#include "core/errors.hpp"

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

// Parameter vector layout: [tau_up, tau_down, L, y0_0, y1_0, y0_1, y1_1, ...].
struct Problem {
  const std::vector<StepData>& steps;
  std::size_t n = 0;
  [[nodiscard]] std::size_t p() const { return 3 + 2 * steps.size(); }

  void residuals(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* jac) const {
    r.resize(static_cast<Eigen::Index>(n));
    if (jac != nullptr) {
      jac->setZero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(p()));
    }
    Eigen::Index row = 0;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const auto& st = steps[i];
      const Eigen::Index tau_col = st.up ? 0 : 1;
      const auto y0_col = static_cast<Eigen::Index>(3 + 2 * i);
      const StepLevels lv{x(y0_col), x(y0_col + 1)};
      for (const auto& s : st.samples) {
        const Eval e = evaluate(s, lv, x(tau_col), x(2));
        r(row) = s.value - e.y;
        if (jac != nullptr) {
          // Jacobian of the model (the residual's is its negative; the normal equations don't care).
          (*jac)(row, tau_col) = e.d_tau;
          (*jac)(row, 2) = e.d_l;
          (*jac)(row, y0_col) = e.d_y0;
          (*jac)(row, y0_col + 1) = e.d_y1;
        }
        ++row;
      }
    }
  }
};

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
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (std::isfinite(guess.levels[i].y0) && std::isfinite(guess.levels[i].y1)) {
      usable.push_back(steps[i]);
      start_levels.push_back(guess.levels[i]);
    }
  }
  Problem prob{usable};
  for (const auto& st : usable) {
    prob.n += st.samples.size();
  }
  const auto p = static_cast<Eigen::Index>(prob.p());
  if (prob.n <= prob.p()) {
    throw BadInput("step fit: fewer samples than parameters");
  }
  Eigen::VectorXd x(p);
  x(0) = guess.tau_up;
  x(1) = guess.tau_down;
  x(2) = guess.dead_time;
  for (std::size_t i = 0; i < usable.size(); ++i) {
    x(static_cast<Eigen::Index>(3 + 2 * i)) = start_levels[i].y0;
    x(static_cast<Eigen::Index>(4 + 2 * i)) = start_levels[i].y1;
  }

  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  prob.residuals(x, r, &jac);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  FopdtFit fit;
  for (fit.iterations = 0; fit.iterations < max_iterations; ++fit.iterations) {
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd jtr = jac.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
      Eigen::VectorXd step = a.ldlt().solve(jtr);
      Eigen::VectorXd trial = x + step;
      trial(0) = std::max(trial(0), kMinTau);
      trial(1) = std::max(trial(1), kMinTau);
      trial(2) = std::max(trial(2), 0.0);
      Eigen::VectorXd r_trial;
      prob.residuals(trial, r_trial, nullptr);
      const double c = r_trial.squaredNorm();
      if (c < cost) {
        const double gain = (cost - c) / std::max(cost, 1e-300);
        x = trial;
        cost = c;
        lambda = std::max(lambda / 3.0, 1e-12);
        improved = true;
        prob.residuals(x, r, &jac);
        if (gain < 1e-12 || step.cwiseAbs().maxCoeff() < 1e-12) {
          fit.converged = true;
        }
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved) {
      fit.converged = true;  // no step lowers the cost: at the minimum to working precision
    }
    if (fit.converged) {
      break;
    }
  }

  const auto n = static_cast<double>(prob.n);
  const double s2 = cost / (n - static_cast<double>(p));
  const Eigen::MatrixXd cov = s2 * (jac.transpose() * jac).ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  auto est = [&](Eigen::Index k) { return Estimate{x(k), std::sqrt(std::max(0.0, cov(k, k)))}; };
  fit.tau_up = est(0);
  fit.tau_down = est(1);
  fit.dead_time = est(2);
  for (std::size_t i = 0; i < usable.size(); ++i) {
    fit.levels.push_back({x(static_cast<Eigen::Index>(3 + 2 * i)), x(static_cast<Eigen::Index>(4 + 2 * i))});
  }
  fit.residual_rms = std::sqrt(cost / n);
  fit.samples = prob.n;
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
