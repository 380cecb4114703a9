#pragma once
// Holds a simulated run to the wall clock: a monitor whose metrics a scraper reads must live its
// seconds as they pass, even on a simulated bench whose clock would otherwise race ahead. On a
// real bench the run already waits in host time and the pacer never sleeps.

#include <chrono>
#include <thread>

#include "core/time/duration.hpp"

namespace timerig::procedures::monitor {

class WallClockPacer {
 public:
  WallClockPacer() : start_(std::chrono::steady_clock::now()) {}
  /// Sleeps until `elapsed` of wall-clock time has passed since construction.
  void wait_until(Duration elapsed) const {
    std::this_thread::sleep_until(start_ + std::chrono::nanoseconds(elapsed.count()));
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace timerig::procedures::monitor
