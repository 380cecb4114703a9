#include "procedures/commission/step_chain_model.hpp"

#include <algorithm>
#include <cmath>

namespace timerig::procedures::commission {

namespace {

/// One exponential piece y(t) = A + (B - A) exp(-(t - t0) / tau) for t >= t0 (B before t0), with
/// the gradients of A and B over the parameters; tau and t0 are parameter columns (t0 = L + shift).
struct Piece {
  double a = 0;
  double b = 0;
  double tau = 1;
  double t0 = 0;
  const Eigen::VectorXd* grad_a = nullptr;
  const Eigen::VectorXd* grad_b = nullptr;
  Eigen::Index tau_col = -1;  ///< -1: a constant piece (A = B)
};

/// Partials of a point value or of an integral by A, B, tau and t0.
struct Partials {
  double value = 0;
  double d_a = 0;
  double d_b = 0;
  double d_tau = 0;
  double d_t0 = 0;
};

Partials point(const Piece& p, double t) {
  const double u = t - p.t0;
  if (p.tau_col < 0 || u <= 0) {
    return {p.b, 0, 1, 0, 0};
  }
  const double e = std::exp(-u / p.tau);
  const double span = p.b - p.a;
  return {p.a + span * e, 1 - e, e, span * e * u / (p.tau * p.tau), span * e / p.tau};
}

/// The integral over [t1, t2] (t1 <= t2); before t0 the piece holds B.
Partials integral(const Piece& p, double t1, double t2) {
  Partials out;
  if (t2 <= t1) {
    return out;
  }
  if (p.tau_col < 0 || t2 <= p.t0) {
    out.value = p.b * (t2 - t1);
    out.d_b = t2 - t1;
    return out;
  }
  if (t1 < p.t0) {
    // The constant part's dependence on t0 cancels the curve's: the piece is continuous there.
    out.value = p.b * (p.t0 - t1);
    out.d_b = p.t0 - t1;
    t1 = p.t0;
  }
  const double u1 = t1 - p.t0;
  const double u2 = t2 - p.t0;
  const double e1 = std::exp(-u1 / p.tau);
  const double e2 = std::exp(-u2 / p.tau);
  const double span = p.b - p.a;
  out.value += p.a * (t2 - t1) + span * p.tau * (e1 - e2);
  out.d_a += (t2 - t1) - p.tau * (e1 - e2);
  out.d_b += p.tau * (e1 - e2);
  out.d_tau += span * ((e1 - e2) + (e1 * u1 - e2 * u2) / p.tau);
  out.d_t0 += span * (e1 - e2);
  return out;
}

void accumulate(Eigen::RowVectorXd& row, const Piece& p, const Partials& d, double scale) {
  row += (scale * d.d_a) * p.grad_a->transpose();
  row += (scale * d.d_b) * p.grad_b->transpose();
  if (p.tau_col >= 0) {
    row(p.tau_col) += scale * d.d_tau;
    row(kDeadTimeCol) += scale * d.d_t0;
  }
}

Eigen::VectorXd unit(Eigen::Index p, Eigen::Index col) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(p);
  v(col) = 1.0;
  return v;
}

/// Walks the chain: calls `visit(i, before, after)` with each step's two pieces (before and after
/// its command takes effect).
template <typename Visit>
void walk(const std::vector<StepData>& steps, const ChainLayout& layout, const Eigen::VectorXd& x, Visit visit) {
  const Eigen::Index p = layout.parameters;
  const double dead = x(kDeadTimeCol);
  Eigen::VectorXd s_grad;
  double s = 0;
  Eigen::VectorXd prev_y1_grad;
  double prev_y1 = 0;
  Eigen::Index prev_tau_col = kTauUpCol;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto& st = steps[i];
    const Eigen::Index tau_col = st.up ? kTauUpCol : kTauDownCol;
    Eigen::VectorXd y1_grad = unit(p, layout.y1_col[i]);
    const double y1 = x(layout.y1_col[i]);
    Piece before;
    Eigen::VectorXd before_b_grad;
    if (layout.y0_col[i] >= 0) {
      s = x(layout.y0_col[i]);
      s_grad = unit(p, layout.y0_col[i]);
      before = {s, s, 1, 0, &s_grad, &s_grad, -1};
    } else {
      // Still on the previous step's curve, which started D earlier at speed s (now s_prev).
      const double d = st.since_previous;
      const double tau_prev = x(prev_tau_col);
      before_b_grad = s_grad;
      before = {prev_y1, s, tau_prev, dead - d, &prev_y1_grad, &before_b_grad, prev_tau_col};
      const Partials at_switch = point(before, dead);
      Eigen::VectorXd next_grad = at_switch.d_a * prev_y1_grad + at_switch.d_b * before_b_grad;
      next_grad(prev_tau_col) += at_switch.d_tau;
      // d/dL of the previous curve at L: t0 moves with L, so the switch speed does not depend on it.
      s = at_switch.value;
      s_grad = std::move(next_grad);
    }
    const Piece after{y1, s, x(tau_col), dead, &y1_grad, &s_grad, tau_col};
    visit(i, before, after);
    prev_y1 = y1;
    prev_y1_grad = std::move(y1_grad);
    prev_tau_col = tau_col;
  }
}

}  // namespace

ChainLayout chain_layout(const std::vector<StepData>& steps) {
  ChainLayout layout;
  layout.y1_col.resize(steps.size());
  layout.y0_col.resize(steps.size());
  Eigen::Index col = 3;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const bool continues = i > 0 && steps[i].since_previous > 0;
    layout.y0_col[i] = continues ? -1 : col++;
    layout.y1_col[i] = col++;
    layout.samples += steps[i].samples.size();
  }
  layout.parameters = col;
  return layout;
}

void chain_residuals(const std::vector<StepData>& steps, const ChainLayout& layout, const Eigen::VectorXd& x,
                     Eigen::VectorXd& r, Eigen::MatrixXd* jac) {
  r.resize(static_cast<Eigen::Index>(layout.samples));
  if (jac != nullptr) {
    jac->setZero(static_cast<Eigen::Index>(layout.samples), layout.parameters);
  }
  const double dead = x(kDeadTimeCol);
  Eigen::Index row = 0;
  Eigen::RowVectorXd partials(layout.parameters);
  walk(steps, layout, x, [&](std::size_t i, const Piece& before, const Piece& after) {
    for (const auto& s : steps[i].samples) {
      double model = 0;
      partials.setZero();
      if (s.t_b > s.t_a) {
        // A mean over the interval: the part before the switch on the old curve, the rest on the new.
        const double w = s.t_b - s.t_a;
        const Partials pb = integral(before, s.t_a, std::min(s.t_b, dead));
        const Partials pa = integral(after, std::max(s.t_a, dead), s.t_b);
        model = (pb.value + pa.value) / w;
        accumulate(partials, before, pb, 1.0 / w);
        accumulate(partials, after, pa, 1.0 / w);
      } else {
        const Piece& piece = s.t_a < dead ? before : after;
        const Partials pt = point(piece, s.t_a);
        model = pt.value;
        accumulate(partials, piece, pt, 1.0);
      }
      r(row) = s.value - model;
      if (jac != nullptr) {
        jac->row(row) = partials;
      }
      ++row;
    }
  });
}

std::vector<StepLevels> chain_levels(const std::vector<StepData>& steps, const ChainLayout& layout,
                                     const Eigen::VectorXd& x) {
  std::vector<StepLevels> out;
  walk(steps, layout, x, [&](std::size_t, const Piece&, const Piece& after) { out.push_back({after.b, after.a}); });
  return out;
}

}  // namespace timerig::procedures::commission
