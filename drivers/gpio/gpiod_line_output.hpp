#pragma once
// Trigger lines driven from the host: a libgpiod v1 output line, and a PulseOutput that fires
// pulses on any such line at requested canonical times. Host-driven pulses are only as punctual as
// the host's scheduling, so each fired pulse is stamped with the clock read right after the line
// was set (and its uncertainty says so): a camera trigger from the rig is the precise path, this
// is the fallback when no rig channel is free.

#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/time/clock.hpp"
#include "drivers/output/pulse_output.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace timerig::drivers {

/// Something whose level the host can set.
class LineDriver {
 public:
  virtual ~LineDriver() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  virtual void set(bool high) = 0;
};

class GpiodOutputLine final : public LineDriver {
 public:
  GpiodOutputLine(const std::string& chip, unsigned offset, bool initial_high = false,
                  const std::string& consumer = "timerig");
  ~GpiodOutputLine() override;
  GpiodOutputLine(const GpiodOutputLine&) = delete;
  GpiodOutputLine& operator=(const GpiodOutputLine&) = delete;
  [[nodiscard]] std::string name() const override { return name_; }
  void set(bool high) override;

 private:
  std::string name_;
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
};

class HostPulseOutput final : public PulseOutput {
 public:
  /// `set_latency_sigma`: the scatter between asking for an edge and the line moving.
  HostPulseOutput(LineDriver& line, const HostClock& clock, Duration set_latency_sigma = microseconds(50));
  [[nodiscard]] std::string name() const override { return line_.name(); }
  std::uint32_t schedule(HostTime at, Duration width) override;
  std::vector<FiredPulse> take_fired() override { return std::exchange(fired_, {}); }
  [[nodiscard]] Duration lead_time() const override { return milliseconds(1); }
  /// Drives every edge that is due now; returns when the next one is due (or nullopt).
  std::optional<HostTime> service();

 private:
  struct Pending {
    std::uint32_t id;
    HostTime at;
    Duration width;
    bool rose = false;
    FiredPulse fired;
  };
  LineDriver& line_;
  const HostClock& clock_;
  Duration sigma_;
  std::uint32_t next_id_ = 1;
  std::deque<Pending> pending_;
  std::vector<FiredPulse> fired_;
  HostTime last_fall_{};  ///< when the line last went inactive
};

}  // namespace timerig::drivers
