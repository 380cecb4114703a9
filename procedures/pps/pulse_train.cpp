#include "procedures/pps/pulse_train.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace timerig::procedures::pps {

void apply_guard(const std::vector<std::int64_t>& stamps_ns, const PulseGuard& guard, PulseTrainResult& out) {
  auto fits = [&](std::int64_t from, std::int64_t to, std::int64_t& periods) {
    const double dt = static_cast<double>(to - from);
    periods = std::llround(dt / guard.nominal_period_ns);
    if (periods < 1) {
      return false;
    }
    const double allowed = guard.tolerance_ns + guard.max_rate_ppm * 1e-6 * dt;
    return std::abs(dt - static_cast<double>(periods) * guard.nominal_period_ns) <= allowed;
  };
  // The anchor is the first edge that a pulse follows one period later: a spurious first edge
  // must not become the reference the whole train is judged against.
  std::size_t anchor = stamps_ns.size();
  for (std::size_t i = 0; i < stamps_ns.size() && anchor == stamps_ns.size(); ++i) {
    for (std::size_t j = i + 1; j < stamps_ns.size(); ++j) {
      std::int64_t n = 0;
      if (fits(stamps_ns[i], stamps_ns[j], n) && n == 1) {
        anchor = i;
        break;
      }
      if (stamps_ns[j] - stamps_ns[i] > static_cast<std::int64_t>(2 * guard.nominal_period_ns)) {
        break;
      }
    }
  }
  for (std::size_t i = 0; i < anchor && i < stamps_ns.size(); ++i) {
    out.spurious_stamps_ns.push_back(stamps_ns[i]);
    ++out.spurious;
  }
  if (anchor == stamps_ns.size()) {
    return;
  }
  out.pulses.push_back({0, stamps_ns[anchor], std::nullopt});
  for (std::size_t i = anchor + 1; i < stamps_ns.size(); ++i) {
    std::int64_t n = 0;
    const auto& last = out.pulses.back();
    if (fits(last.stamp_ns, stamps_ns[i], n)) {
      out.missed += static_cast<std::uint64_t>(n - 1);
      out.pulses.push_back({last.index + n, stamps_ns[i], std::nullopt});
    } else {
      out.spurious_stamps_ns.push_back(stamps_ns[i]);
      ++out.spurious;
    }
  }
}

AllanPoint overlapping_adev(const std::vector<std::optional<double>>& phase_s, double period_s, std::size_t m) {
  AllanPoint p;
  p.tau_s = static_cast<double>(m) * period_s;
  long double sum = 0;
  for (std::size_t i = 0; i + 2 * m < phase_s.size(); ++i) {
    if (phase_s[i] && phase_s[i + m] && phase_s[i + 2 * m]) {
      const double d = *phase_s[i + 2 * m] - 2 * *phase_s[i + m] + *phase_s[i];
      sum += static_cast<long double>(d) * d;
      ++p.terms;
    }
  }
  if (p.terms > 0) {
    p.adev = std::sqrt(static_cast<double>(sum / (2.0L * p.terms * p.tau_s * p.tau_s)));
  }
  return p;
}

void fit_pulses(const PulseGuard& guard, const std::vector<double>& taus_s, PulseTrainResult& out) {
  const auto n = out.pulses.size();
  if (n < 3) {
    throw BadInput("pps: only " + std::to_string(n) + " pulse(s) passed the pulse-rate guard; need at least 3");
  }
  // Work relative to the first pulse so that 1e18-ns epochs never meet a 1e-6 rate in one product.
  const std::int64_t t0 = out.pulses.front().stamp_ns;
  double sk = 0;
  double st = 0;
  for (const auto& p : out.pulses) {
    sk += static_cast<double>(p.index);
    st += static_cast<double>(p.stamp_ns - t0);
  }
  const double mk = sk / static_cast<double>(n);
  const double mt = st / static_cast<double>(n);
  double skk = 0;
  double skt = 0;
  for (const auto& p : out.pulses) {
    const double dk = static_cast<double>(p.index) - mk;
    skk += dk * dk;
    skt += dk * (static_cast<double>(p.stamp_ns - t0) - mt);
  }
  out.period_ns = skt / skk;
  double ss = 0;
  out.residuals_ns.clear();
  out.abs_jitter.clear();
  for (const auto& p : out.pulses) {
    const double fit = mt + (static_cast<double>(p.index) - mk) * out.period_ns;
    const double r = static_cast<double>(p.stamp_ns - t0) - fit;
    out.residuals_ns.push_back(r);
    out.abs_jitter.add_ns(std::llround(std::abs(r)));
    ss += r * r;
  }
  const double dof = static_cast<double>(n) - 2.0;
  out.jitter_rms_ns = std::sqrt(ss / dof);
  out.period_sigma_ns = out.jitter_rms_ns / std::sqrt(skk);
  out.frequency_offset_ppm = (out.period_ns / guard.nominal_period_ns - 1.0) * 1e6;

  // Phase (time error against the nominal period) on the pulse grid, gaps where pulses were missed.
  const auto last_index = static_cast<std::size_t>(out.pulses.back().index);
  std::vector<std::optional<double>> phase(last_index + 1);
  for (const auto& p : out.pulses) {
    phase[static_cast<std::size_t>(p.index)] =
        (static_cast<double>(p.stamp_ns - t0) - static_cast<double>(p.index) * guard.nominal_period_ns) * 1e-9;
  }
  out.adev.clear();
  const double period_s = guard.nominal_period_ns * 1e-9;
  for (const double tau : taus_s) {
    const auto m = static_cast<std::size_t>(std::llround(tau / period_s));
    if (m >= 1 && 2 * m < phase.size()) {
      out.adev.push_back(overlapping_adev(phase, period_s, m));
    }
  }
}

PulseTrainResult analyse_pulse_train(const std::vector<std::int64_t>& stamps_ns, const PulseGuard& guard,
                                     const std::vector<double>& taus_s) {
  PulseTrainResult out;
  apply_guard(stamps_ns, guard, out);
  fit_pulses(guard, taus_s, out);
  return out;
}

}  // namespace timerig::procedures::pps
