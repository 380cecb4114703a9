#pragma once
// The discrete-event heart of the simulated world. Every mock schedules its future on one
// scheduler; time jumps from event to event, so ten simulated minutes cost only the events in them.
// Events at the same instant run in the order they were scheduled, which keeps runs deterministic.

#include <cstdint>
#include <functional>
#include <queue>
#include <unordered_set>
#include <vector>

#include "core/time/timestamp.hpp"

namespace timerig::sim {

using EventId = std::uint64_t;

class EventScheduler {
 public:
  using Callback = std::function<void()>;

  [[nodiscard]] SimTime now() const { return now_; }

  /// Schedules `cb` at `when`; a time in the past runs at the current instant (never backwards).
  EventId schedule_at(SimTime when, Callback cb);
  EventId schedule_after(Duration delay, Callback cb) { return schedule_at(now_ + delay, std::move(cb)); }
  /// Cancels a pending event; returns false if it already ran or never existed.
  bool cancel(EventId id);

  /// Runs the earliest pending event. Returns false when nothing is pending.
  bool run_next();
  /// Runs every event due at or before `until`, then leaves the clock at `until`.
  void run_until(SimTime until);
  void run_for(Duration d) { run_until(now_ + d); }

  [[nodiscard]] std::size_t pending() const { return live_.size(); }
  [[nodiscard]] std::uint64_t events_run() const { return events_run_; }

 private:
  struct Entry {
    SimTime when;
    EventId id;  // ids grow monotonically, so they double as the FIFO tie-break
    Callback cb;
  };
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const { return a.when != b.when ? a.when > b.when : a.id > b.id; }
  };
  std::priority_queue<Entry, std::vector<Entry>, Later> queue_;
  std::unordered_set<EventId> live_;  // scheduled, not yet run, not cancelled
  SimTime now_{};
  EventId next_id_ = 1;
  std::uint64_t events_run_ = 0;
};

}  // namespace timerig::sim
