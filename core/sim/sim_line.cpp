#include "core/sim/sim_line.hpp"

#include <algorithm>
#include <stdexcept>

namespace timerig::sim {

void SimLine::set(SimTime when, double level) {
  if (!history_.empty() && when < history_.back().when) {
    throw std::logic_error("SimLine::set: time went backwards");
  }
  if (!history_.empty() && history_.back().level == level) {
    return;
  }
  history_.push_back({when, level});
  for (const auto& listener : listeners_) {
    listener(when, level);
  }
}

double SimLine::level_at(SimTime t) const {
  auto it = std::upper_bound(history_.begin(), history_.end(), t,
                             [](SimTime v, const Transition& tr) { return v < tr.when; });
  return it == history_.begin() ? 0.0 : std::prev(it)->level;
}

double SimLine::integral(SimTime t0, SimTime t1) const {
  if (!(t0 < t1)) {
    return 0.0;
  }
  double sum = 0.0;
  auto it = std::upper_bound(history_.begin(), history_.end(), t0,
                             [](SimTime v, const Transition& tr) { return v < tr.when; });
  double level = it == history_.begin() ? 0.0 : std::prev(it)->level;
  SimTime cursor = t0;
  for (; it != history_.end() && it->when < t1; ++it) {
    sum += level * to_seconds(it->when - cursor);
    cursor = it->when;
    level = it->level;
  }
  sum += level * to_seconds(t1 - cursor);
  return sum;
}

std::vector<std::pair<SimTime, double>> SimLine::transitions(SimTime t0, SimTime t1) const {
  std::vector<std::pair<SimTime, double>> out;
  for (const auto& tr : history_) {
    if (t0 < tr.when && tr.when <= t1) {
      out.emplace_back(tr.when, tr.level);
    }
  }
  return out;
}

void SimLine::forget_before(SimTime t) {
  auto it = std::upper_bound(history_.begin(), history_.end(), t,
                             [](SimTime v, const Transition& tr) { return v < tr.when; });
  if (it == history_.begin()) {
    return;
  }
  // Keep the transition in force at t; everything before it is history no query can need.
  history_.erase(history_.begin(), std::prev(it));
}

}  // namespace timerig::sim
