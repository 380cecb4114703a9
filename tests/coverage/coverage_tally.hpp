#pragma once
// Coverage of published uncertainties. A procedure run on a simulated bench with random truths
// publishes each quantity with a one-sigma uncertainty (or a 95 % interval); a trial is covered
// when that 95 % interval holds the simulator's truth. An honest error bar covers 90-99 % of trials:
// fewer means the sigma is too narrow (a wrong result however good the value), more means it is
// too wide to be useful. The tally keeps the trials per quantity, prints the table and judges each
// row with a binomial test, so a small CI run only fails on evidence, while the benchmark's many
// seeds pin the rate down.

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace timerig::coverage {

/// 1.96: the half-width, in sigmas, of a two-sided 95 % normal interval.
inline constexpr double kZ95 = 1.959963984540054;

struct GoalBand {
  double min_coverage = 0.90;
  double max_coverage = 0.99;
};

struct Row {
  std::string quantity;
  int trials = 0;
  int covered = 0;
  double worst_abs_z = 0.0;  ///< largest |estimate - truth| / sigma seen (sigma-published rows)
  /// A hard bound, not an interval: it must hold in every trial (judged by that, not by the band).
  bool hard = false;
  [[nodiscard]] double coverage() const { return trials > 0 ? static_cast<double>(covered) / trials : 0.0; }
};

/// P(X <= k) for X ~ Binomial(n, p), summed in log space so large n stays exact enough.
inline double binomial_cdf(int k, int n, double p) {
  if (k < 0) {
    return 0.0;
  }
  if (k >= n) {
    return 1.0;
  }
  double sum = 0.0;
  const double lp = std::log(p);
  const double lq = std::log1p(-p);
  for (int i = 0; i <= k; ++i) {
    const double log_choose = std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0);
    sum += std::exp(log_choose + i * lp + (n - i) * lq);
  }
  return std::min(1.0, sum);
}

enum class Verdict { in_band, too_narrow, too_wide };

/// Too narrow when so few covered trials are unlikely (< alpha) even at the band's lowest
/// coverage; too wide when so many are unlikely even at its highest.
inline Verdict judge(const Row& row, GoalBand band = {}, double alpha = 1e-3) {
  if (row.trials == 0) {
    return Verdict::in_band;
  }
  if (row.hard) {
    return row.covered == row.trials ? Verdict::in_band : Verdict::too_narrow;
  }
  if (binomial_cdf(row.covered, row.trials, band.min_coverage) < alpha) {
    return Verdict::too_narrow;
  }
  if (1.0 - binomial_cdf(row.covered - 1, row.trials, band.max_coverage) < alpha) {
    return Verdict::too_wide;
  }
  return Verdict::in_band;
}

class Tally {
 public:
  /// One trial of a quantity published as estimate +- sigma (one sigma).
  void add_sigma(const std::string& quantity, double estimate, double sigma, double truth) {
    Row& r = row(quantity);
    const double z = sigma > 0 ? std::abs(estimate - truth) / sigma : std::numeric_limits<double>::infinity();
    r.trials += 1;
    r.covered += z <= kZ95 ? 1 : 0;
    r.worst_abs_z = std::max(r.worst_abs_z, z);
  }
  /// One trial of a quantity published as a 95 % interval [lo, hi] (an unbounded side is +-inf).
  void add_interval(const std::string& quantity, double lo, double hi, double truth) {
    Row& r = row(quantity);
    r.trials += 1;
    r.covered += (truth >= lo && truth <= hi) ? 1 : 0;
  }
  /// One trial of a hard bound |estimate - truth| <= bound, which must hold every time.
  void add_hard_bound(const std::string& quantity, double estimate, double bound, double truth) {
    Row& r = row(quantity);
    r.hard = true;
    r.trials += 1;
    r.covered += std::abs(estimate - truth) <= bound ? 1 : 0;
    r.worst_abs_z = std::max(r.worst_abs_z, bound > 0 ? std::abs(estimate - truth) / bound : 0.0);
  }
  void merge(const Tally& other) {
    for (const auto& [name, o] : other.rows_) {
      Row& r = row(name);
      r.hard = r.hard || o.hard;
      r.trials += o.trials;
      r.covered += o.covered;
      r.worst_abs_z = std::max(r.worst_abs_z, o.worst_abs_z);
    }
  }
  [[nodiscard]] std::vector<Row> rows() const {
    std::vector<Row> out;
    for (const auto& [name, r] : rows_) {
      out.push_back(r);
    }
    return out;
  }
  [[nodiscard]] const Row* find(const std::string& quantity) const {
    const auto it = rows_.find(quantity);
    return it == rows_.end() ? nullptr : &it->second;
  }
  /// The table: quantity, covered/trials, coverage %, worst |z|, verdict.
  [[nodiscard]] std::string table(GoalBand band = {}, double alpha = 1e-3) const {
    std::string out;
    char line[256];
    std::snprintf(line, sizeof line, "%-44s %9s %9s %8s  %s\n", "quantity", "covered", "coverage", "worst|z|",
                  "verdict");
    out += line;
    for (const auto& [name, r] : rows_) {
      const Verdict v = judge(r, band, alpha);
      std::snprintf(line, sizeof line, "%-44s %4d/%-4d %8.1f%% %8.2f  %s\n", name.c_str(), r.covered, r.trials,
                    100.0 * r.coverage(), r.worst_abs_z,
                    r.hard                  ? (v == Verdict::in_band ? "ok (hard bound: every trial)" : "BOUND BROKEN")
                    : v == Verdict::in_band ? "ok"
                    : v == Verdict::too_narrow ? "TOO NARROW"
                                               : "TOO WIDE");
      out += line;
    }
    return out;
  }

 private:
  Row& row(const std::string& quantity) {
    Row& r = rows_[quantity];
    r.quantity = quantity;
    return r;
  }
  std::map<std::string, Row> rows_;
};

}  // namespace timerig::coverage
