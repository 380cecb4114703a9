#include "rig/firmware/core/pulse_scheduler.hpp"

namespace timerig::rig::firmware {

using protocol::ErrorCode;

protocol::ErrorCode PulseScheduler::schedule(uint8_t channel, const Pulse& pulse) {
  if (channel >= hal_.output_channels() || channel >= kMaxOutputChannels) {
    return ErrorCode::bad_channel;
  }
  if (pulse.width == 0 || pulse.width >= clock_.half_period()) {
    return ErrorCode::bad_argument;
  }
  Channel& ch = channels_[channel];
  if (ch.count >= kPulsesPerChannel) {
    return ErrorCode::queue_full;
  }
  // Insertion keeps the queue in time order; equal times keep their request order.
  uint8_t at = ch.count;
  while (at > 0 && ch.queue[at - 1].at > pulse.at) {
    ch.queue[at] = ch.queue[at - 1];
    --at;
  }
  ch.queue[at] = pulse;
  ++ch.count;
  return ErrorCode::none;
}

void PulseScheduler::fired(uint8_t channel, uint32_t at_raw, uint32_t width) {
  if (channel >= kMaxOutputChannels) {
    return;
  }
  Channel& ch = channels_[channel];
  ch.fired_raw = at_raw;
  ch.fired_width = width;
  __atomic_store_n(&ch.fired_flag, 1, __ATOMIC_RELEASE);
}

PulseScheduler::Report PulseScheduler::make_report(uint8_t channel, const Pulse& p, uint64_t fired_at, uint32_t width,
                                                   uint8_t flags) {
  Report r{};
  r.pulse_id = p.id;
  r.fired_ticks = fired_at;
  r.width_ticks = width;
  r.channel = channel;
  r.flags = flags;
  return r;
}

void PulseScheduler::arm_next(uint8_t channel, uint64_t now) {
  Channel& ch = channels_[channel];
  if (ch.armed || ch.count == 0) {
    return;
  }
  Pulse next = ch.queue[0];
  const uint64_t earliest = now + hal_.min_lead_ticks();
  if (next.at < earliest) {
    next.at = earliest;
    next.late = true;
  } else if (next.at - now >= clock_.half_period()) {
    return;  // too far ahead for the compare register; armed on a later poll
  }
  if (!hal_.arm_pulse(channel, clock_.raw_of(next.at), next.width, next.active_low)) {
    return;  // the hardware is busy; try again next poll
  }
  for (uint8_t i = 1; i < ch.count; ++i) {
    ch.queue[i - 1] = ch.queue[i];
  }
  --ch.count;
  ch.armed = true;
  ch.armed_pulse = next;
}

uint32_t PulseScheduler::service(uint64_t now, Report* out, uint32_t capacity) {
  uint32_t n = 0;
  for (uint8_t c = 0; c < kMaxOutputChannels && c < hal_.output_channels(); ++c) {
    Channel& ch = channels_[c];
    if (ch.armed && __atomic_load_n(&ch.fired_flag, __ATOMIC_ACQUIRE) != 0) {
      if (n >= capacity) {
        continue;  // reported on the next poll
      }
      __atomic_store_n(&ch.fired_flag, 0, __ATOMIC_RELAXED);
      const Pulse& p = ch.armed_pulse;
      const uint64_t fired_at = clock_.extend(ch.fired_raw);
      // Late when armed too close to its time, or when the hardware had to fire it after it.
      const bool late = p.late || fired_at > p.at;
      if (late) {
        ++late_count_;
      }
      out[n++] = make_report(c, p, fired_at, ch.fired_width, late ? protocol::kPulseLate : 0);
      ch.armed = false;
    }
    arm_next(c, now);
  }
  return n;
}

uint32_t PulseScheduler::cancel_all(Report* out, uint32_t capacity) {
  uint32_t n = 0;
  for (uint8_t c = 0; c < kMaxOutputChannels; ++c) {
    Channel& ch = channels_[c];
    if (ch.armed) {
      hal_.disarm_pulse(c);
      if (n < capacity) {
        out[n++] = make_report(c, ch.armed_pulse, ch.armed_pulse.at, 0, protocol::kPulseCancelled);
      }
      ch.armed = false;
      __atomic_store_n(&ch.fired_flag, 0, __ATOMIC_RELAXED);
    }
    for (uint8_t i = 0; i < ch.count; ++i) {
      if (n < capacity) {
        out[n++] = make_report(c, ch.queue[i], ch.queue[i].at, 0, protocol::kPulseCancelled);
      }
    }
    ch.count = 0;
  }
  return n;
}

uint16_t PulseScheduler::pending() const {
  uint16_t n = 0;
  for (const Channel& ch : channels_) {
    n = static_cast<uint16_t>(n + ch.count + (ch.armed ? 1 : 0));
  }
  return n;
}

}  // namespace timerig::rig::firmware
