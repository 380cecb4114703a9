#pragma once
// The rig's firmware, portable over the Hal: it answers the host's protocol (hello, timesync,
// schedule pulse, configure input, status, set counter), reports fired pulses and captured edges,
// and rejects garbage with error replies. A command that arrives again with its sequence number (the
// host retries until it hears an answer) gets the first answer again and is not run twice. No heap,
// no OS, no exceptions; the same object runs on the MCU, under QEMU and inside the host-side sim rig.

#include <stddef.h>
#include <stdint.h>

#include "rig/firmware/core/command_history.hpp"
#include "rig/firmware/core/counter_extender.hpp"
#include "rig/firmware/core/hal.hpp"
#include "rig/firmware/core/pulse_scheduler.hpp"
#include "rig/firmware/core/spsc_ring.hpp"
#include "rig/protocol/frame.hpp"

namespace timerig::rig::firmware {

struct FirmwareVersion {
  uint8_t major = 0;
  uint8_t minor = 0;
  uint8_t patch = 0;
};

// Boards have 2 to 16 capture inputs (one per motor tachometer on an octocopter bench, plus PPS).
inline constexpr uint8_t kMaxInputChannels = 16;
inline constexpr uint32_t kEdgeLogCapacity = 256;

class FirmwareCore {
 public:
  FirmwareCore(Hal& hal, FirmwareVersion version);

  /// Announces the rig (an unsolicited Identify with the new boot counter). Call once after boot.
  void boot();

  /// Received link bytes; `counter_at_arrival` is the timer when the chunk's last byte arrived.
  void on_rx(const uint8_t* data, size_t length, uint32_t counter_at_arrival);
  /// Interrupt side: the armed pulse of `channel` fired at `at_raw` with `width` ticks.
  void on_pulse_fired(uint8_t channel, uint32_t at_raw, uint32_t width) { pulses_.fired(channel, at_raw, width); }
  /// Interrupt side: an input edge was captured at `counter` (protocol::Edge in `edge`).
  void on_capture(uint8_t channel, uint8_t edge, uint32_t counter);
  /// Interrupt side: the capture hardware of `channel` lost at least `count` edges.
  void on_capture_lost(uint8_t channel, uint32_t count);

  /// Main loop: extends the counter, arms pulses, reports fired pulses and logged edges.
  void poll();

  /// The extended counter now (reads the hardware).
  uint64_t now_ticks() { return clock_.update(hal_.counter()); }

  /// The extended counter as of the last hardware read (no new read: for simulators' ground truth).
  [[nodiscard]] uint64_t last_extended_ticks() const { return clock_.last(); }
  [[nodiscard]] uint32_t frames_rejected() const { return frames_rejected_; }
  /// Edges lost since boot: to a full log, or in the capture hardware.
  [[nodiscard]] uint32_t edges_dropped() const { return edges_.dropped() + capture_lost(); }
  [[nodiscard]] uint32_t capture_lost() const { return __atomic_load_n(&capture_lost_, __ATOMIC_RELAXED); }
  [[nodiscard]] uint32_t commands_repeated() const { return commands_repeated_; }
  [[nodiscard]] uint32_t edges_pending() const { return edges_.size(); }
  [[nodiscard]] uint16_t pulses_pending() const { return pulses_.pending(); }

 private:
  struct CapturedEdge {
    uint32_t raw;
    uint8_t channel;
    uint8_t edge;
  };

  using Outcome = CommandHistory::Outcome;

  void handle(const protocol::Frame& frame, uint32_t counter_at_arrival);
  /// Runs a command once: a repeat of one already run gets the same answer again.
  void handle_command(const protocol::Frame& frame);
  void handle_timesync(const protocol::Frame& frame, uint32_t counter_at_arrival);
  Outcome schedule(const protocol::Frame& frame);
  Outcome configure_input(const protocol::Frame& frame);
  /// Loads the counter; the pulses it cancels go to `cancelled`, to be reported after the ack.
  Outcome set_counter(const protocol::Frame& frame, PulseScheduler::Report* cancelled, uint32_t& cancelled_count);
  void send_identify(uint32_t nonce);
  void send_status();
  void send_outcome(const protocol::Frame& request, Outcome outcome);
  void send_error(uint16_t seq, uint8_t type, protocol::ErrorCode code, uint32_t detail = 0);
  void report_pulses(const PulseScheduler::Report* reports, uint32_t n);
  void drain_edges();

  template <class Msg>
  void send(const Msg& msg) {
    uint8_t wire[protocol::kMaxWireFrame];
    const size_t n = protocol::encode_message(msg, tx_seq_++, wire, sizeof wire);
    hal_.link_write(wire, n);
  }

  Hal& hal_;
  FirmwareVersion version_;
  CounterExtender clock_;
  PulseScheduler pulses_;
  SpscRing<CapturedEdge, kEdgeLogCapacity> edges_;
  CommandHistory commands_;
  uint8_t input_edges_[kMaxInputChannels] = {};
  uint32_t capture_lost_ = 0;  // written by the capture interrupt
  uint32_t commands_repeated_ = 0;
  protocol::FrameDecoder decoder_;
  uint16_t tx_seq_ = 0;
  uint16_t edge_seq_ = 0;
  uint32_t frames_rejected_ = 0;
};

}  // namespace timerig::rig::firmware
