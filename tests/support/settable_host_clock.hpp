#pragma once
// A host clock a test sets from any thread (a link's event thread reads it while the test moves
// it), so the stamps a backend takes can be checked exactly.

#include <atomic>
#include <cstdint>

#include "core/time/clock.hpp"

namespace timerig::test {

class SettableHostClock final : public HostClock {
 public:
  explicit SettableHostClock(std::int64_t start_ns) : ns(start_ns) {}
  [[nodiscard]] HostTime now() const override { return HostTime::from_ns(ns.load()); }
  std::atomic<std::int64_t> ns;
};

}  // namespace timerig::test
