#include "drivers/edges/mock/mock_gps.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/sim/wiring.hpp"

namespace timerig::drivers {

MockGpsParams MockGpsParams::parse(const config::ConfigNode& section) {
  section.expect_keys({"driver", "rig_channel", "host_device", "host_latency_us", "host_latency_sigma_us", "mock"});
  MockGpsParams p;
  p.rig_channel = static_cast<int>(section.integer_or("rig_channel", -1, config::Range::between(-1, 63)));
  const auto mock = section.optional_child("mock");
  if (!mock) {
    return p;
  }
  mock->expect_keys({"jitter_ns", "missed_at_s", "spurious_at_s", "pulse_width_ms", "quantization", "host"});
  p.jitter_ns = mock->number_or("jitter_ns", 0.0, config::Range::non_negative());
  if (mock->has("missed_at_s")) {
    p.missed_at_s = mock->numbers("missed_at_s", config::Range::positive());
  }
  if (mock->has("spurious_at_s")) {
    p.spurious_at_s = mock->numbers("spurious_at_s", config::Range::positive());
  }
  p.pulse_width_ms = mock->number_or("pulse_width_ms", 100.0, config::Range::between(0.001, 900.0));
  if (const auto q = mock->optional_child("quantization")) {
    q->expect_keys({"tick_ns", "receiver_drift_ppm"});
    p.quantization_tick_ns = q->number("tick_ns", config::Range::between(0.0, 1e6));
    p.receiver_drift_ppm = q->number_or("receiver_drift_ppm", 0.0, config::Range::between(-1000, 1000));
  }
  if (const auto h = mock->optional_child("host")) {
    h->expect_keys({"latency_ns", "jitter_ns"});
    p.host_latency_ns = h->number_or("latency_ns", p.host_latency_ns, config::Range::non_negative());
    p.host_jitter_ns = h->number_or("jitter_ns", p.host_jitter_ns, config::Range::non_negative());
  }
  return p;
}

MockGps::MockGps(sim::SimWorld& world, MockGpsParams params)
    : world_(world), params_(std::move(params)), rng_(world.rng("gps.pps")) {
  tick_phase_ns_ = params_.quantization_tick_ns > 0 ? rng_.uniform(0.0, params_.quantization_tick_ns) : 0.0;
  spurious_sorted_ = params_.spurious_at_s;
  std::sort(spurious_sorted_.begin(), spurious_sorted_.end());
  next_second_ = static_cast<std::int64_t>(std::floor(world_.now().seconds())) + 1;
}

bool MockGps::is_missed(std::int64_t second) const {
  return std::any_of(params_.missed_at_s.begin(), params_.missed_at_s.end(),
                     [&](double s) { return std::llround(s) == second; });
}

double MockGps::quantization_error_ns(std::int64_t second) const {
  if (params_.quantization_tick_ns <= 0) {
    return 0.0;
  }
  // The receiver's ticks fall every tick*(1 - drift) of true time from a random phase; the pulse
  // leaves on the first tick at or after the ideal instant. As the receiver clock drifts the error
  // walks through [0, tick): the sawtooth.
  const double tick = params_.quantization_tick_ns * (1.0 - params_.receiver_drift_ppm * 1e-6);
  const double ideal = static_cast<double>(second) * 1e9;
  const double ticks = std::ceil((ideal - tick_phase_ns_) / tick);
  return tick_phase_ns_ + ticks * tick - ideal;
}

void MockGps::emit(SimTime at) {
  const auto width = from_milliseconds(params_.pulse_width_ms);
  auto drive = [this, width](const std::string& line) {
    auto& wire = world_.line(line);
    wire.set(world_.now(), 1.0);
    world_.scheduler().schedule_after(width, [&wire, this] { wire.set(world_.now(), 0.0); });
  };
  world_.scheduler().schedule_at(at, [this, drive] {
    drive(sim::kGpsPpsLine);
    if (params_.rig_channel >= 0) {
      drive(sim::rig_input_line(params_.rig_channel));
    }
  });
}

void MockGps::run_until(SimTime until) {
  while (SimTime::from_ns(next_second_ * 1000000000) <= until) {
    const std::int64_t s = next_second_++;
    // Spurious pulses falling before this second go out first, in time order.
    while (next_spurious_ < spurious_sorted_.size() && spurious_sorted_[next_spurious_] < static_cast<double>(s)) {
      const auto at = SimTime::from_epoch(from_seconds(spurious_sorted_[next_spurious_++]));
      truth_.push_back({at, true, static_cast<std::int64_t>(std::floor(at.seconds()))});
      emit(at);
    }
    if (is_missed(s)) {
      continue;
    }
    const double q = quantization_error_ns(s);
    const double jitter = rng_.normal(0.0, params_.jitter_ns);
    const auto at = SimTime::from_ns(s * 1000000000 + std::llround(q + jitter));
    truth_.push_back({at, false, s});
    if (reports_quantization()) {
      // The report of a pulse goes out about half a second before it (on the serial port).
      QuantizationReport report{GpsTime::from_ns(s * 1000000000), Duration{std::llround(q)}, HostTime{}};
      world_.scheduler().schedule_at(at - milliseconds(500), [this, report]() mutable {
        report.received = sim::to_host(world_.now());
        reports_.push_back(report);
      });
    }
    emit(at);
  }
}

std::vector<QuantizationReport> MockGps::take_quantization_reports() { return std::exchange(reports_, {}); }

}  // namespace timerig::drivers
