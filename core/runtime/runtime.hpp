#pragma once
// How a procedure lets time pass. A procedure never sleeps or reads a clock itself: it asks its
// Runtime to wait, and the Runtime either runs the simulated world's scheduler up to that instant
// (a ten-minute mocked session runs in milliseconds) or sleeps on the host while pumping the real
// devices' I/O.

#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "core/runtime/io_pumps.hpp"
#include "core/runtime/stop_signals.hpp"
#include "core/sim/sim_world.hpp"
#include "core/time/clock.hpp"

namespace timerig {

/// Wall-clock time for provenance (record start/end). Simulated runs use a fixed epoch plus sim time
/// so that reruns under one seed produce identical records.
class WallClock {
 public:
  virtual ~WallClock() = default;
  /// Nanoseconds since the Unix epoch, UTC.
  [[nodiscard]] virtual std::int64_t utc_ns() const = 0;
  /// ISO 8601 with milliseconds and a Z suffix.
  [[nodiscard]] std::string utc_iso() const;
};

class SystemWallClock final : public WallClock {
 public:
  [[nodiscard]] std::int64_t utc_ns() const override;
};

class Runtime {
 public:
  using Pump = IoPumps::Pump;
  using PumpRegistration = IoPumps::Registration;

  virtual ~Runtime() = default;
  [[nodiscard]] virtual const HostClock& clock() const = 0;
  [[nodiscard]] virtual const WallClock& wall_clock() const = 0;
  [[nodiscard]] HostTime now() const { return clock().now(); }
  /// Lets time pass until `t` (returns early only when a stop was requested).
  virtual void wait_until(HostTime t) = 0;
  void wait_for(Duration d) { wait_until(now() + d); }
  /// Lets time pass until `t` even after a stop was requested: only for the short, safe shutdown
  /// a stop itself calls for (commanding motors to zero, closing a valve), which needs time to act.
  virtual void wait_until_even_if_stopped(HostTime t) { wait_until(t); }
  [[nodiscard]] virtual bool simulated() const = 0;
  /// The simulated world, or nullptr on real hardware.
  [[nodiscard]] virtual sim::SimWorld* world() { return nullptr; }
  /// Registers a device's I/O pump (run while time passes) for as long as the returned
  /// registration lives. Simulated devices act from events of the simulated world instead, so a
  /// simulated runtime keeps no pumps.
  [[nodiscard]] virtual PumpRegistration add_pump(Pump pump) = 0;

  /// Watchdogs, a simulated event or a signal (StopSignals) ask a running procedure to stop;
  /// procedures check between steps, and waits return early once it is asked.
  void request_stop() { stop_requested_ = true; }
  [[nodiscard]] bool stop_requested() const;

 private:
  std::atomic<bool> stop_requested_{false};
};

class SimRuntime final : public Runtime {
 public:
  /// `epoch_utc_ns` is the wall-clock instant that sim time 0 stands for.
  explicit SimRuntime(sim::SimWorld& world, std::int64_t epoch_utc_ns = 1767225600LL * 1000000000LL);
  [[nodiscard]] const HostClock& clock() const override { return host_clock_; }
  [[nodiscard]] const WallClock& wall_clock() const override { return wall_; }
  void wait_until(HostTime t) override;
  void wait_until_even_if_stopped(HostTime t) override;
  [[nodiscard]] bool simulated() const override { return true; }
  [[nodiscard]] sim::SimWorld* world() override { return &world_; }
  [[nodiscard]] PumpRegistration add_pump(Pump /*pump*/) override { return {}; }

 private:
  class SimWallClock final : public WallClock {
   public:
    SimWallClock(const sim::SimWorld& world, std::int64_t epoch) : world_(world), epoch_(epoch) {}
    [[nodiscard]] std::int64_t utc_ns() const override { return epoch_ + world_.now().ns(); }

   private:
    const sim::SimWorld& world_;
    std::int64_t epoch_;
  };
  sim::SimWorld& world_;
  sim::SimHostClock host_clock_;
  SimWallClock wall_;
};

class RealRuntime final : public Runtime {
 public:
  [[nodiscard]] const HostClock& clock() const override { return clock_; }
  [[nodiscard]] const WallClock& wall_clock() const override { return wall_; }
  void wait_until(HostTime t) override;
  void wait_until_even_if_stopped(HostTime t) override;
  [[nodiscard]] bool simulated() const override { return false; }
  [[nodiscard]] PumpRegistration add_pump(Pump pump) override { return pumps_.add(std::move(pump)); }

 private:
  void pass_time_until(HostTime t, bool stop_early);
  MonotonicHostClock clock_;
  SystemWallClock wall_;
  IoPumps pumps_;
};

}  // namespace timerig
