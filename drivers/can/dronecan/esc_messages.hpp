#pragma once
// The two DroneCAN messages an ESC speaks, from the public DSDL (uavcan/equipment/esc/):
//
//   1030.RawCommand.uavcan   signature 0x217F5C87D7EC951D
//     int14[<=20] cmd        # -8192..8191; negative = reverse; the last field, so its length is
//                            # implied by the payload size (tail array optimisation)
//   1034.Status.uavcan       signature 0xA9AF28AEA2FBB254, 110 bits
//     uint32  error_count
//     float16 voltage        # volt
//     float16 current        # ampere
//     float16 temperature    # kelvin
//     int18   rpm
//     uint7   power_rating_pct
//     uint5   esc_index

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace timerig::can::dronecan {

inline constexpr std::uint16_t kRawCommandId = 1030;
inline constexpr std::uint64_t kRawCommandSignature = 0x217F5C87D7EC951DULL;
inline constexpr std::uint16_t kEscStatusId = 1034;
inline constexpr std::uint64_t kEscStatusSignature = 0xA9AF28AEA2FBB254ULL;

inline constexpr int kRawCommandMax = 8191;
inline constexpr std::size_t kRawCommandMaxLength = 20;

struct RawCommand {
  std::vector<std::int16_t> cmd;
};

struct EscStatus {
  std::uint32_t error_count = 0;
  float voltage = 0;
  float current = 0;
  float temperature_k = 0;
  std::int32_t rpm = 0;  ///< int18: -131072..131071
  std::uint8_t power_rating_pct = 0;
  std::uint8_t esc_index = 0;
};

/// Encodes RawCommand; values are saturated to the int14 range and at most 20 are sent.
std::vector<std::uint8_t> encode(const RawCommand& m);
std::vector<std::uint8_t> encode(const EscStatus& m);

/// Decoders return nothing for a payload that cannot be this message (too short, too long).
std::optional<RawCommand> decode_raw_command(std::span<const std::uint8_t> payload);
std::optional<EscStatus> decode_esc_status(std::span<const std::uint8_t> payload);

/// Throttle fraction (-1..1) to the RawCommand value, and back.
std::int16_t throttle_to_raw(double throttle);
double raw_to_throttle(std::int16_t raw);

}  // namespace timerig::can::dronecan
