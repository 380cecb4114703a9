#include "core/runtime/runtime.hpp"

#include <ctime>
#include <thread>

#include <fmt/format.h>

namespace timerig {

std::string WallClock::utc_iso() const {
  const std::int64_t ns = utc_ns();
  const std::time_t secs = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}.{:03d}Z", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                     tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>((ns / 1000000) % 1000));
}

std::int64_t SystemWallClock::utc_ns() const {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

bool Runtime::stop_requested() const { return stop_requested_ || StopSignals::raised(); }

SimRuntime::SimRuntime(sim::SimWorld& world, std::int64_t epoch_utc_ns)
    : world_(world), host_clock_(world), wall_(world, epoch_utc_ns) {}

void SimRuntime::wait_until(HostTime t) {
  // Run in slices so that a stop requested by an event callback (a watchdog) takes effect promptly.
  const SimTime until = sim::to_sim(t);
  auto& scheduler = world_.scheduler();
  while (scheduler.now() < until && !stop_requested()) {
    const SimTime slice = std::min(until, scheduler.now() + milliseconds(100));
    scheduler.run_until(slice);
  }
}

void SimRuntime::wait_until_even_if_stopped(HostTime t) {
  if (world_.scheduler().now() < sim::to_sim(t)) {
    world_.scheduler().run_until(sim::to_sim(t));
  }
}

void RealRuntime::wait_until(HostTime t) { pass_time_until(t, /*stop_early=*/true); }

void RealRuntime::wait_until_even_if_stopped(HostTime t) { pass_time_until(t, /*stop_early=*/false); }

void RealRuntime::pass_time_until(HostTime t, bool stop_early) {
  while (!(stop_early && stop_requested())) {
    const HostTime now = clock_.now();
    if (!(now < t)) {
      return;
    }
    const Duration remaining = t - now;
    const Duration slice = std::min<Duration>(remaining, milliseconds(5));
    if (!pumps_.run(slice)) {
      std::this_thread::sleep_for(slice);
    }
  }
}

}  // namespace timerig
