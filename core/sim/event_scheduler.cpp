#include "core/sim/event_scheduler.hpp"

#include <utility>

namespace timerig::sim {

EventId EventScheduler::schedule_at(SimTime when, Callback cb) {
  const EventId id = next_id_++;
  queue_.push(Entry{when < now_ ? now_ : when, id, std::move(cb)});
  live_.insert(id);
  return id;
}

bool EventScheduler::cancel(EventId id) { return live_.erase(id) > 0; }

bool EventScheduler::run_next() {
  while (!queue_.empty()) {
    // priority_queue::top is const; the callback is moved out before pop, which is safe because the
    // entry is discarded right after.
    Entry entry = std::move(const_cast<Entry&>(queue_.top()));  // NOLINT(cppcoreguidelines-pro-type-const-cast)
    queue_.pop();
    if (live_.erase(entry.id) == 0) {
      continue;  // cancelled
    }
    now_ = entry.when;
    ++events_run_;
    entry.cb();
    return true;
  }
  return false;
}

void EventScheduler::run_until(SimTime until) {
  while (!queue_.empty() && queue_.top().when <= until) {
    run_next();
  }
  if (now_ < until) {
    now_ = until;
  }
}

}  // namespace timerig::sim
