#pragma once
// The simulated world a mocked bench lives in: one scheduler, one seed, and the named wires that
// connect mocks to each other (the sim rig's LED output lights the mock camera's sensor, its
// trigger output starts an exposure, a mock GPS drives the PPS line the rig and host both watch).
//
// In the simulated world the canonical host clock *is* true time: host time = sim time. Every
// other clock (rig, camera, GPS receiver) is an Oscillator against it. Only mocks may call
// to_host()/to_sim(); estimators never see SimTime.

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "core/sim/event_scheduler.hpp"
#include "core/sim/rng.hpp"
#include "core/sim/sim_line.hpp"
#include "core/time/clock.hpp"

namespace timerig::sim {

inline HostTime to_host(SimTime t) { return HostTime::from_ns(t.ns()); }
inline SimTime to_sim(HostTime t) { return SimTime::from_ns(t.ns()); }

class SimWorld {
 public:
  explicit SimWorld(std::uint64_t seed) : seed_(seed) {}
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  [[nodiscard]] EventScheduler& scheduler() { return scheduler_; }
  [[nodiscard]] SimTime now() const { return scheduler_.now(); }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }
  /// An independent random stream for the named component.
  [[nodiscard]] Rng rng(std::string_view component) const { return Rng::stream(seed_, component); }
  /// The named wire, created on first use.
  SimLine& line(const std::string& name) {
    auto& slot = lines_[name];
    if (!slot) {
      slot = std::make_unique<SimLine>();
    }
    return *slot;
  }

 private:
  std::uint64_t seed_;
  EventScheduler scheduler_;
  std::map<std::string, std::unique_ptr<SimLine>> lines_;
};

/// The canonical host clock of a simulated bench.
class SimHostClock final : public HostClock {
 public:
  explicit SimHostClock(const SimWorld& world) : world_(world) {}
  [[nodiscard]] HostTime now() const override { return to_host(world_.now()); }

 private:
  const SimWorld& world_;
};

}  // namespace timerig::sim
