#pragma once
// Output pulses requested ahead of time, per channel, in extended rig ticks. The hardware arms one
// pulse per channel at a time; the scheduler keeps the rest in time order and arms the next when the
// previous one has fired. A pulse whose time is already too close (or past) is fired as soon as the
// hardware allows, and any pulse whose achieved active edge came after its requested time is
// reported late; one too far ahead for an unambiguous compare waits.

#include <stdint.h>

#include "rig/firmware/core/counter_extender.hpp"
#include "rig/firmware/core/hal.hpp"
#include "rig/protocol/messages.hpp"

namespace timerig::rig::firmware {

inline constexpr uint8_t kMaxOutputChannels = 4;
inline constexpr uint8_t kPulsesPerChannel = 16;

class PulseScheduler {
 public:
  struct Pulse {
    uint32_t id = 0;
    uint64_t at = 0;
    uint32_t width = 0;
    bool active_low = false;
    bool late = false;
  };
  /// A fired (or cancelled) pulse, ready to report.
  using Report = protocol::PulseFired;

  PulseScheduler(Hal& hal, const CounterExtender& clock) : hal_(hal), clock_(clock) {}

  /// Queues a pulse. Errors: bad_channel, bad_argument (zero width), queue_full.
  protocol::ErrorCode schedule(uint8_t channel, const Pulse& pulse);

  /// Interrupt side: the hardware produced the armed pulse of `channel`.
  void fired(uint8_t channel, uint32_t at_raw, uint32_t width);

  /// Main loop: collects fired pulses (into `out`, up to `capacity`, returns how many) and arms the
  /// next pulse of each idle channel. `now` is the freshly extended counter.
  uint32_t service(uint64_t now, Report* out, uint32_t capacity);

  /// Drops every pending and armed pulse, reporting each as cancelled.
  uint32_t cancel_all(Report* out, uint32_t capacity);

  [[nodiscard]] uint16_t pending() const;
  [[nodiscard]] uint32_t late_count() const { return late_count_; }

 private:
  struct Channel {
    Pulse queue[kPulsesPerChannel];  // sorted by `at`
    uint8_t count = 0;
    bool armed = false;
    Pulse armed_pulse;
    // Written by the interrupt, read by the main loop.
    uint32_t fired_raw = 0;
    uint32_t fired_width = 0;
    uint8_t fired_flag = 0;
  };
  void arm_next(uint8_t channel, uint64_t now);
  static Report make_report(uint8_t channel, const Pulse& p, uint64_t fired_at, uint32_t width, uint8_t flags);

  Hal& hal_;
  const CounterExtender& clock_;
  Channel channels_[kMaxOutputChannels];
  uint32_t late_count_ = 0;
};

}  // namespace timerig::rig::firmware
