#pragma once
// The hardware the firmware core runs on, reduced to what it needs: a free-running timer that
// wraps, one-shot pulse outputs, input capture, and the link's bytes. The MCU board, the QEMU
// machine and the host-side sim rig each implement it; the core above it is one piece of code.
//
// Calls the other way, from the port into the core (FirmwareCore):
//   on_rx(bytes, n, counter)       main context; `counter` = the timer when the chunk's last byte
//                                  arrived (per byte on a UART, per packet on USB)
//   on_pulse_fired(ch, at, width)  may be an interrupt; the edge the timer really produced
//   on_capture(ch, edge, counter)  may be an interrupt; the captured counter value of an input edge
//   on_capture_lost(ch, count)     may be an interrupt; edges the capture hardware lost (at least)
//   poll()                         main loop, at least once per half counter period
//
// Freestanding: no heap, no exceptions, no RTTI. The destructor is protected and non-virtual so
// that no deleting destructor (and no operator delete) is ever needed.

#include <stddef.h>
#include <stdint.h>

#include "rig/protocol/messages.hpp"

namespace timerig::rig::firmware {

inline constexpr size_t kSerialLength = 16;

class Hal {
 public:
  // --- free-running timer -------------------------------------------------------------------
  /// The hardware counter now; it counts up at timer_hz() and wraps at 2^counter_bits().
  virtual uint32_t counter() = 0;
  /// Loads the hardware counter (the protocol's set-counter test hook uses it to reach a wrap).
  virtual void set_counter(uint32_t value) = 0;
  [[nodiscard]] virtual uint32_t timer_hz() const = 0;
  /// 1..32.
  [[nodiscard]] virtual uint8_t counter_bits() const = 0;

  // --- outputs (LED, camera trigger) ----------------------------------------------------------
  [[nodiscard]] virtual uint8_t output_channels() const = 0;
  /// Arms one pulse on `channel`: active edge when the counter reaches `at_counter`, inactive edge
  /// `width_ticks` later. At most one pulse per channel is armed at a time; the core asks for
  /// `at_counter` at least min_lead_ticks() ahead and less than half a counter period away. Should
  /// the counter pass `at_counter` before the compare is set up, the port fires at once and reports
  /// the achieved edge (which the core flags late): it never waits for the counter to wrap.
  /// Returns false if the hardware refused (the core tries again on a later poll).
  virtual bool arm_pulse(uint8_t channel, uint32_t at_counter, uint32_t width_ticks, bool active_low) = 0;
  /// Cancels an armed pulse that has not fired yet.
  virtual void disarm_pulse(uint8_t channel) = 0;
  /// How far ahead a compare must be armed to be sure to fire (interrupt latency, write time).
  [[nodiscard]] virtual uint32_t min_lead_ticks() const = 0;

  // --- inputs -------------------------------------------------------------------------------
  [[nodiscard]] virtual uint8_t input_channels() const = 0;
  /// Enables capture of the given edges (protocol::Edge bitmask; 0 disables).
  virtual void configure_capture(uint8_t channel, uint8_t edges) = 0;

  // --- link ---------------------------------------------------------------------------------
  /// Queues bytes for transmission. The core reads counter() for a transmit stamp immediately
  /// before it encodes and hands over a frame, so a port should start sending without delay.
  virtual void link_write(const uint8_t* data, size_t length) = 0;

  // --- identity -----------------------------------------------------------------------------
  /// Incremented by the port on every boot (backup register, flash, or the simulator's count).
  [[nodiscard]] virtual uint32_t boot_counter() const = 0;
  /// The unit's serial, NUL-padded to kSerialLength.
  virtual void serial(char out[kSerialLength]) const = 0;
  /// What the timer counts (crystal, or the internal RC oscillator after a fallback).
  [[nodiscard]] virtual protocol::ClockSource clock_source() const = 0;

 protected:
  Hal() = default;
  ~Hal() = default;
  Hal(const Hal&) = default;
  Hal& operator=(const Hal&) = default;
};

}  // namespace timerig::rig::firmware
