#pragma once
// The outcome of the commands among the last kCommandWindow sequence numbers, so that a command
// the host sends again (its reply was lost, or it was slow) is answered the same way and not run a
// second time: no second pulse, no second counter load. A slot is keyed by the sequence number
// and also holds the type and a CRC of the payload, so that only the very same command matches.

#include <stdint.h>

#include "rig/protocol/crc32.hpp"
#include "rig/protocol/frame.hpp"

namespace timerig::rig::firmware {

class CommandHistory {
 public:
  struct Outcome {
    protocol::ErrorCode code = protocol::ErrorCode::none;  ///< none: acknowledged
    uint32_t detail = 0;                                   ///< the error's detail
  };

  /// The outcome of an earlier run of this very command, or nullptr when it is new.
  /// Whether this very command ran before; its outcome is then in `outcome`.
  bool find(const protocol::Frame& command, Outcome& outcome) const {
    const Slot& s = slots_[command.seq % kSlots];
    if (s.type != command.type || s.seq != command.seq || s.payload_crc != payload_crc(command)) {
      return false;
    }
    outcome = Outcome{s.code, s.detail};
    return true;
  }

  void remember(const protocol::Frame& command, Outcome outcome) {
    Slot& s = slots_[command.seq % kSlots];
    s.type = command.type;
    s.seq = command.seq;
    s.payload_crc = payload_crc(command);
    s.code = outcome.code;
    s.detail = outcome.detail;
  }

  /// A new session (hello): its sequence numbers start over.
  void clear() {
    for (Slot& s : slots_) s.type = kUnused;
  }

 private:
  static constexpr uint16_t kSlots = protocol::kCommandWindow;
  static_assert((0x10000 % kSlots) == 0, "slots must divide the sequence space so a wrap keeps its slot");

  /// A hello is never remembered, so its type marks a free slot.
  static constexpr protocol::MsgType kUnused = protocol::MsgType::hello;

  struct Slot {
    uint32_t payload_crc = 0;
    uint32_t detail = 0;
    uint16_t seq = 0;
    protocol::MsgType type = kUnused;
    protocol::ErrorCode code = protocol::ErrorCode::none;
  };
  static_assert(sizeof(Slot) == 12);

  static uint32_t payload_crc(const protocol::Frame& f) { return protocol::crc32(f.payload, f.payload_length); }

  Slot slots_[kSlots];
};

}  // namespace timerig::rig::firmware
