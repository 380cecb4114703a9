#pragma once
// UAVCAN v0 (DroneCAN) transport over classic CAN: the 29-bit identifier, the tail byte, and
// transfers split into frames and put back together.
//
// Message frame identifier (service_not_message = 0):
//   bits 28..24 priority (0 highest) | 23..8 message data type id | 7 = 0 | 6..0 source node id
// Service frame identifier (service_not_message = 1):
//   28..24 priority | 23..16 service type id | 15 request_not_response | 14..8 destination | 7 = 1 | 6..0 source
// Tail byte (last byte of every frame):
//   bit 7 start of transfer | bit 6 end of transfer | bit 5 toggle | bits 4..0 transfer id
// A transfer that fits 7 bytes is one frame. A longer one starts with the transfer CRC (two bytes,
// little-endian) and 5 payload bytes, continues with up to 7 per frame, the toggle bit alternating
// from 0, and every frame carries the same transfer id.

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <tuple>
#include <vector>

#include "drivers/can/can_frame.hpp"

namespace timerig::can::dronecan {

inline constexpr std::uint8_t kPriorityHighest = 0;
inline constexpr std::uint8_t kPriorityMedium = 16;
inline constexpr std::uint8_t kPriorityLowest = 31;

struct FrameId {
  std::uint8_t priority = kPriorityMedium;
  bool service = false;
  std::uint16_t data_type_id = 0;  ///< 16 bits for messages, 8 for services
  std::uint8_t source_node_id = 0;
  bool request = false;                  ///< services only
  std::uint8_t destination_node_id = 0;  ///< services only
};

std::uint32_t encode_frame_id(const FrameId& id);
FrameId decode_frame_id(std::uint32_t can_id);

struct TailByte {
  bool start = false;
  bool end = false;
  bool toggle = false;
  std::uint8_t transfer_id = 0;  ///< 0..31
};

std::uint8_t encode_tail(const TailByte& t);
TailByte decode_tail(std::uint8_t byte);

/// Splits a message transfer into its CAN frames.
std::vector<CanFrame> encode_message_transfer(const FrameId& id, std::uint64_t data_type_signature,
                                              std::uint8_t transfer_id, std::span<const std::uint8_t> payload);

struct Transfer {
  FrameId id;
  std::uint8_t transfer_id = 0;
  std::vector<std::uint8_t> payload;
  HostTime first_frame_received{};
  HostTime received{};  ///< stamp of the last frame: when the transfer was complete
};

struct ReassemblyCounters {
  std::uint64_t transfers = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t toggle_errors = 0;  ///< frame out of order, repeated, or of another transfer
  std::uint64_t malformed = 0;      ///< no tail byte, short non-final frame, standard id
  std::uint64_t ignored = 0;        ///< data types not registered
};

/// Reassembles message transfers of registered data types, per (source node, data type).
class TransferReassembler {
 public:
  /// Accept messages of `data_type_id`, whose multi-frame transfers carry a CRC seeded with `signature`.
  void accept(std::uint16_t data_type_id, std::uint64_t signature) { signatures_[data_type_id] = signature; }
  /// Feeds one received frame; returns the transfer it completed, if any.
  std::optional<Transfer> push(const CanFrame& frame);
  [[nodiscard]] const ReassemblyCounters& counters() const { return counters_; }

 private:
  struct State {
    std::uint8_t transfer_id = 0;
    bool next_toggle = false;
    std::uint16_t expected_crc = 0;
    std::vector<std::uint8_t> payload;
    HostTime first_frame_received{};
    bool active = false;
  };
  std::map<std::uint16_t, std::uint64_t> signatures_;
  std::map<std::pair<std::uint8_t, std::uint16_t>, State> states_;
  ReassemblyCounters counters_;
};

}  // namespace timerig::can::dronecan
