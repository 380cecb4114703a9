#pragma once
// A signal wire in the simulated world: an LED's light, a trigger line, a PPS line. Drivers of the
// wire (the sim rig's outputs, a mock GPS) set its level at sim times; consumers (a mock camera
// integrating light over an exposure, a mock GPIO chip seeing edges) read or subscribe to it.

#include <functional>
#include <vector>

#include "core/time/timestamp.hpp"

namespace timerig::sim {

class SimLine {
 public:
  using Listener = std::function<void(SimTime when, double level)>;

  /// Sets the level from `when` on. Times must not go backwards.
  void set(SimTime when, double level);
  /// Level at t (the last transition at or before t).
  [[nodiscard]] double level_at(SimTime t) const;
  /// Integral of the level over [t0, t1) in level-seconds: light collected by an exposure window.
  [[nodiscard]] double integral(SimTime t0, SimTime t1) const;
  /// Transitions strictly inside (t0, t1]: (time, new level).
  [[nodiscard]] std::vector<std::pair<SimTime, double>> transitions(SimTime t0, SimTime t1) const;
  /// Called on every level change, at the moment it happens.
  void subscribe(Listener listener) { listeners_.push_back(std::move(listener)); }
  /// Drops history before t (keeping the level in force at t) so long runs stay in bounded memory.
  void forget_before(SimTime t);

 private:
  struct Transition {
    SimTime when;
    double level;
  };
  std::vector<Transition> history_;
  std::vector<Listener> listeners_;
};

}  // namespace timerig::sim
