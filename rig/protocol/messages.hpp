#pragma once
// The messages of the rig protocol. Each is a packed little-endian struct whose layout *is* the
// wire layout (both the Cortex-M4 and the host are little-endian; the static_asserts pin every
// size so a change to a struct is a deliberate protocol change, visible in review).
//
// Host -> rig requests have low type codes, rig -> host messages have the high bit set. Time on
// the rig is in ticks of its free-running timer (`Identify::timer_hz`, 1 MHz on the board),
// extended past the hardware counter's wrap to 64 bits by the firmware. Host stamps are
// nanoseconds of the host's canonical clock; the rig only echoes them.
//
// Freestanding: only <stdint.h>/<stddef.h>.

#include <stddef.h>
#include <stdint.h>

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the rig protocol's structs are its wire layout: a little-endian target is required"
#endif

namespace timerig::rig::protocol {

/// Bumped on any change to the frame layout or to a message's layout or meaning.
inline constexpr uint8_t kProtocolVersion = 2;

/// Commands (schedule pulse, configure input, set counter) are retried by the host with their
/// sequence number until answered. The rig remembers the outcome of the commands among the last
/// kCommandWindow sequence numbers it received and answers a repeat with the same reply, without
/// executing it again; the host stops retrying a command once it has numbered this many frames
/// after it. A hello starts a new session and forgets them.
inline constexpr uint16_t kCommandWindow = 128;

enum class MsgType : uint8_t {
  // host -> rig
  hello = 0x01,
  timesync_request = 0x02,
  schedule_pulse = 0x03,
  configure_input = 0x04,
  status_request = 0x05,
  set_counter = 0x06,  ///< test hook: start the extended counter near its wrap
  // rig -> host
  identify = 0x81,  ///< reply to hello; also sent unsolicited after every boot
  timesync_response = 0x82,
  pulse_fired = 0x83,
  edge_event = 0x84,
  status = 0x85,
  ack = 0x90,
  error = 0x91,
};

enum class ErrorCode : uint8_t {
  none = 0,
  bad_cobs = 1,       ///< the frame's byte stuffing is malformed
  truncated = 2,      ///< shorter than header + CRC
  oversized = 3,      ///< longer than the largest frame before its delimiter
  bad_crc = 4,        ///< CRC mismatch: corrupted on the way
  bad_version = 5,    ///< another protocol version
  unknown_type = 6,   ///< a message type this side does not know
  bad_length = 7,     ///< payload length differs from the type's struct size
  bad_channel = 8,    ///< no such output/input channel
  queue_full = 9,     ///< no room for another scheduled pulse
  bad_argument = 10,  ///< a field's value is out of range (zero width, unknown polarity, ...)
};

/// Edge kinds, also used as a bitmask in ConfigureInput::edges.
enum class Edge : uint8_t { rising = 1, falling = 2 };
inline constexpr uint8_t kEdgesNone = 0;
inline constexpr uint8_t kEdgesBoth = 3;

enum class Polarity : uint8_t { active_high = 0, active_low = 1 };

/// What the rig's timer counts: Identify::clock_source and Status::clock_source.
enum class ClockSource : uint8_t {
  crystal = 0,             ///< the board's 8 MHz crystal through the PLL (tens of ppm)
  internal_rc = 1,         ///< no crystal answered: the internal 16 MHz RC oscillator through the PLL (about 1 %)
  internal_rc_no_pll = 2,  ///< neither crystal nor PLL came up: the internal RC oscillator alone (about 1 %)
  emulated = 3,            ///< QEMU or the host-side sim rig: the host's clock or a simulated oscillator
};
inline constexpr uint8_t kClockSourceCount = 4;

constexpr const char* clock_source_name(ClockSource source) {
  switch (source) {
    case ClockSource::crystal:
      return "crystal";
    case ClockSource::internal_rc:
      return "internal_rc";
    case ClockSource::internal_rc_no_pll:
      return "internal_rc_no_pll";
    case ClockSource::emulated:
      return "emulated";
  }
  return "unknown";
}

/// PulseFired::flags
inline constexpr uint8_t kPulseLate = 1;       ///< fired after its requested time (which had passed or was missed)
inline constexpr uint8_t kPulseCancelled = 2;  ///< never fired (counter set, rig shutting down)

/// Request_seq value in an Error about a frame whose header could not be trusted.
inline constexpr uint16_t kUnknownSeq = 0xFFFF;

#pragma pack(push, 1)

struct Hello {
  static constexpr MsgType kType = MsgType::hello;
  uint32_t nonce;  ///< echoed in Identify so the host can match the reply to its request
};
static_assert(sizeof(Hello) == 4);

struct Identify {
  static constexpr MsgType kType = MsgType::identify;
  char serial[16];  ///< NUL-padded
  uint32_t nonce;   ///< the Hello's nonce; 0 in the unsolicited announcement after boot
  uint32_t timer_hz;
  uint32_t boot_counter;  ///< increments on every boot: a change tells the host the rig reset
  uint8_t fw_major;
  uint8_t fw_minor;
  uint8_t fw_patch;
  uint8_t counter_bits;  ///< width of the hardware counter (32 on the board)
  uint8_t output_channels;
  uint8_t input_channels;
  uint16_t edge_log_capacity;
  uint64_t now_ticks;
  uint8_t clock_source;  ///< ClockSource
  uint8_t reserved;
};
static_assert(sizeof(Identify) == 46);

struct TimesyncRequest {
  static constexpr MsgType kType = MsgType::timesync_request;
  int64_t t1_ns;  ///< host send stamp, echoed
};
static_assert(sizeof(TimesyncRequest) == 8);

struct TimesyncResponse {
  static constexpr MsgType kType = MsgType::timesync_response;
  int64_t t1_ns;      ///< echoed from the request
  uint64_t t2_ticks;  ///< rig receive stamp: when the request's last byte arrived
  uint64_t t3_ticks;  ///< rig transmit stamp: taken immediately before the reply is handed to the link
  uint32_t boot_counter;
};
static_assert(sizeof(TimesyncResponse) == 28);

struct SchedulePulse {
  static constexpr MsgType kType = MsgType::schedule_pulse;
  uint32_t pulse_id;  ///< chosen by the host, echoed in PulseFired
  uint64_t at_ticks;  ///< rising (active) edge, extended rig ticks
  uint32_t width_ticks;
  uint8_t channel;
  uint8_t polarity;  ///< Polarity
};
static_assert(sizeof(SchedulePulse) == 18);

struct PulseFired {
  static constexpr MsgType kType = MsgType::pulse_fired;
  uint32_t pulse_id;
  uint64_t fired_ticks;  ///< the active edge the timer achieved
  uint32_t width_ticks;  ///< achieved width
  uint8_t channel;
  uint8_t flags;  ///< kPulseLate | kPulseCancelled
};
static_assert(sizeof(PulseFired) == 18);

struct ConfigureInput {
  static constexpr MsgType kType = MsgType::configure_input;
  uint8_t channel;
  uint8_t edges;  ///< bitmask of Edge; kEdgesNone disables capture
};
static_assert(sizeof(ConfigureInput) == 2);

struct EdgeEvent {
  static constexpr MsgType kType = MsgType::edge_event;
  uint64_t stamp_ticks;  ///< captured by the timer hardware (or the interrupt where there is none)
  /// Edges lost since boot, cumulative (gaps show where): to a full log, or in the capture hardware
  /// (an edge overwritten before it was read, or a both-edge capture whose direction was lost).
  uint32_t dropped;
  uint16_t edge_seq;  ///< per-rig edge counter, wraps
  uint8_t channel;
  uint8_t edge;  ///< Edge
};
static_assert(sizeof(EdgeEvent) == 16);

struct StatusRequest {
  static constexpr MsgType kType = MsgType::status_request;
};
// An empty request still occupies one byte as a C++ struct; its wire payload is empty.

struct Status {
  static constexpr MsgType kType = MsgType::status;
  uint64_t now_ticks;
  uint32_t boot_counter;
  uint32_t edges_dropped;    ///< all edges lost since boot (EdgeEvent::dropped), capture_lost included
  uint32_t frames_rejected;  ///< frames that failed COBS/CRC/length checks since boot
  uint32_t pulses_late;      ///< pulses whose active edge came after the requested time
  uint16_t pulses_pending;
  uint16_t edges_pending;
  uint32_t capture_lost;       ///< of edges_dropped: lost in the capture hardware (at least this many)
  uint32_t commands_repeated;  ///< commands received again (a retry) and answered without running twice
  uint8_t clock_source;        ///< ClockSource
  uint8_t reserved[3];
};
static_assert(sizeof(Status) == 40);

struct SetCounter {
  static constexpr MsgType kType = MsgType::set_counter;
  uint64_t ticks;  ///< new value of the extended counter
};
static_assert(sizeof(SetCounter) == 8);

struct Ack {
  static constexpr MsgType kType = MsgType::ack;
  uint16_t request_seq;
  uint8_t request_type;
  uint8_t reserved;
};
static_assert(sizeof(Ack) == 4);

struct Error {
  static constexpr MsgType kType = MsgType::error;
  uint16_t request_seq;  ///< kUnknownSeq when the header was unreadable
  uint8_t request_type;  ///< 0 when unknown
  uint8_t code;          ///< ErrorCode
  uint32_t detail;       ///< code-specific (the offending length, channel, ...)
};
static_assert(sizeof(Error) == 8);

#pragma pack(pop)

/// Wire payload size of a message struct (StatusRequest has none).
template <class Msg>
constexpr size_t payload_size() {
  if constexpr (Msg::kType == MsgType::status_request) {
    return 0;
  } else {
    return sizeof(Msg);
  }
}

/// Payload size a message type requires, or -1 for a type this protocol version does not know.
constexpr int expected_payload_size(MsgType type) {
  switch (type) {
    case MsgType::hello:
      return static_cast<int>(payload_size<Hello>());
    case MsgType::timesync_request:
      return static_cast<int>(payload_size<TimesyncRequest>());
    case MsgType::schedule_pulse:
      return static_cast<int>(payload_size<SchedulePulse>());
    case MsgType::configure_input:
      return static_cast<int>(payload_size<ConfigureInput>());
    case MsgType::status_request:
      return static_cast<int>(payload_size<StatusRequest>());
    case MsgType::set_counter:
      return static_cast<int>(payload_size<SetCounter>());
    case MsgType::identify:
      return static_cast<int>(payload_size<Identify>());
    case MsgType::timesync_response:
      return static_cast<int>(payload_size<TimesyncResponse>());
    case MsgType::pulse_fired:
      return static_cast<int>(payload_size<PulseFired>());
    case MsgType::edge_event:
      return static_cast<int>(payload_size<EdgeEvent>());
    case MsgType::status:
      return static_cast<int>(payload_size<Status>());
    case MsgType::ack:
      return static_cast<int>(payload_size<Ack>());
    case MsgType::error:
      return static_cast<int>(payload_size<Error>());
  }
  return -1;
}

constexpr const char* msg_type_name(MsgType type) {
  switch (type) {
    case MsgType::hello:
      return "hello";
    case MsgType::timesync_request:
      return "timesync_request";
    case MsgType::schedule_pulse:
      return "schedule_pulse";
    case MsgType::configure_input:
      return "configure_input";
    case MsgType::status_request:
      return "status_request";
    case MsgType::set_counter:
      return "set_counter";
    case MsgType::identify:
      return "identify";
    case MsgType::timesync_response:
      return "timesync_response";
    case MsgType::pulse_fired:
      return "pulse_fired";
    case MsgType::edge_event:
      return "edge_event";
    case MsgType::status:
      return "status";
    case MsgType::ack:
      return "ack";
    case MsgType::error:
      return "error";
  }
  return "unknown";
}

constexpr const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::none:
      return "none";
    case ErrorCode::bad_cobs:
      return "bad_cobs";
    case ErrorCode::truncated:
      return "truncated";
    case ErrorCode::oversized:
      return "oversized";
    case ErrorCode::bad_crc:
      return "bad_crc";
    case ErrorCode::bad_version:
      return "bad_version";
    case ErrorCode::unknown_type:
      return "unknown_type";
    case ErrorCode::bad_length:
      return "bad_length";
    case ErrorCode::bad_channel:
      return "bad_channel";
    case ErrorCode::queue_full:
      return "queue_full";
    case ErrorCode::bad_argument:
      return "bad_argument";
  }
  return "unknown";
}

}  // namespace timerig::rig::protocol
