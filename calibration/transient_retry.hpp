#pragma once
// The store's answer to other writers: a transaction that failed only because of them (a lock not
// granted in time, a deadlock, a serialization failure) has been rolled back and is simply run
// again, after a pause that doubles (with jitter, so that writers that collided do not collide
// again in step), a bounded number of times. What still fails reaches the caller as a StoreError.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <functional>
#include <random>
#include <string>
#include <thread>

#include <fmt/format.h>

#include "calibration/store.hpp"

namespace timerig::calibration {

struct RetryBound {
  std::size_t max_attempts = 12;
  std::chrono::milliseconds first_pause{5};
  std::chrono::milliseconds max_pause{500};
};

/// Runs `transaction(attempt)` (attempt counts from 1) until it returns, throws anything that is not
/// a transient StoreError, or has failed `bound.max_attempts` times; the last failure then becomes a
/// StoreError that says `what` gave up after how many attempts.
template <class Transaction>
auto retry_transient(const RetryBound& bound, const std::function<bool(const StoreError&)>& transient,
                     const std::string& what, Transaction&& transaction) -> decltype(transaction(std::size_t{1})) {
  std::minstd_rand jitter(std::random_device{}());
  auto pause = bound.first_pause;
  for (std::size_t attempt = 1;; ++attempt) {
    try {
      return transaction(attempt);
    } catch (const StoreError& e) {
      if (!transient(e)) {
        throw;
      }
      if (attempt >= bound.max_attempts) {
        throw StoreError(
            fmt::format("{}: gave up after {} attempts, each blocked by other writers: {}", what, attempt, e.what()));
      }
    }
    std::uniform_int_distribution<long> spread(pause.count() / 2, pause.count());
    std::this_thread::sleep_for(std::chrono::milliseconds(spread(jitter)));
    pause = std::min(bound.max_pause, pause * 2);
  }
}

}  // namespace timerig::calibration
