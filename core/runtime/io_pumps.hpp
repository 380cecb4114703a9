#pragma once
// The real runtime's I/O pumps: while a procedure waits, each open device handles whatever is ready.
// A device registers its pump for as long as it lives; the registration it gets back removes the
// pump when the device goes, so a closed device is never polled and an idle runtime sleeps instead
// of spinning through pumps that have nothing left to pump.

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "core/time/duration.hpp"

namespace timerig {

class IoPumps {
 public:
  /// Handles whatever is ready, waiting at most `max_wait`.
  using Pump = std::function<void(Duration max_wait)>;

  /// Keeps one pump registered; move-only. Outliving the IoPumps it came from is harmless.
  class Registration {
   public:
    Registration() = default;
    Registration(const Registration&) = delete;
    Registration& operator=(const Registration&) = delete;
    Registration(Registration&& other) noexcept;
    Registration& operator=(Registration&& other) noexcept;
    ~Registration() { reset(); }
    /// Removes the pump now (a pump running at this moment finishes first).
    void reset();
    [[nodiscard]] bool active() const { return id_ != 0 && !table_.expired(); }

   private:
    friend class IoPumps;
    struct Table;
    Registration(std::weak_ptr<Table> table, std::uint64_t id) : table_(std::move(table)), id_(id) {}
    std::weak_ptr<Table> table_;
    std::uint64_t id_ = 0;
  };

  IoPumps();
  [[nodiscard]] Registration add(Pump pump);
  [[nodiscard]] std::size_t size() const;
  /// Gives each registered pump its share of `slice`; false (and nothing waited) when there are none.
  bool run(Duration slice);

 private:
  std::shared_ptr<Registration::Table> table_;
};

}  // namespace timerig
