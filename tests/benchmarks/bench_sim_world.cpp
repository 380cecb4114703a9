// How fast the simulated world runs: ten simulated minutes of a 1 Hz ping-pong, a 30 fps frame
// clock and a 200 Hz telemetry stream, against a baseline loop that does the same arithmetic with
// no scheduler. Prints the simulated-to-wall speed-up and the ratio to the baseline.

#include <chrono>
#include <cstdio>
#include <functional>

#include "core/sim/oscillator.hpp"
#include "core/sim/sim_world.hpp"

using namespace timerig;

namespace {
double wall_s(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main() {
  constexpr auto kSpan = seconds(600);
  std::uint64_t sink = 0;

  const double scheduled = wall_s([&] {
    sim::SimWorld world(1);
    auto& s = world.scheduler();
    sim::Oscillator rig({.offset_s = 1, .drift_ppm = 20, .random_walk_ppm = 0.01}, world.rng("rig"));
    std::function<void()> ping = [&] {
      sink += static_cast<std::uint64_t>(rig.local_ns(s.now()));
      s.schedule_after(seconds(1), ping);
    };
    std::function<void()> frame = [&] {
      ++sink;
      s.schedule_after(from_seconds(1.0 / 30), frame);
    };
    std::function<void()> telemetry = [&] {
      ++sink;
      s.schedule_after(milliseconds(5), telemetry);
    };
    s.schedule_at(SimTime{}, ping);
    s.schedule_at(SimTime{}, frame);
    s.schedule_at(SimTime{}, telemetry);
    s.run_until(SimTime{} + kSpan);
  });

  const double baseline = wall_s([&] {
    sim::Oscillator rig({.offset_s = 1, .drift_ppm = 20, .random_walk_ppm = 0.01}, sim::Rng(1));
    for (std::int64_t t = 0; t <= kSpan.count(); t += seconds(1).count()) {
      sink += static_cast<std::uint64_t>(rig.local_ns(SimTime::from_ns(t)));
    }
    for (std::int64_t t = 0; t <= kSpan.count(); t += from_seconds(1.0 / 30).count()) {
      ++sink;
    }
    for (std::int64_t t = 0; t <= kSpan.count(); t += milliseconds(5).count()) {
      ++sink;
    }
  });

  std::printf("sim_world: 600 s simulated (138600 events) in %.4f s wall: %.0fx faster than real time\n", scheduled,
              600.0 / scheduled);
  std::printf("sim_world: scheduler cost vs plain loop baseline: %.1fx (baseline %.5f s) [sink %llu]\n",
              scheduled / baseline, baseline, static_cast<unsigned long long>(sink % 10));
  return 0;
}
