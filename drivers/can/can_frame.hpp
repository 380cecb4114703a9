#pragma once
// One classic CAN frame as the host sees it: identifier, payload and the host stamp of its arrival
// (the kernel's receive stamp on SocketCAN, the delivery instant on the mock bus).

#include <array>
#include <cstdint>
#include <span>

#include "core/time/timestamp.hpp"

namespace timerig::can {

struct CanFrame {
  std::uint32_t id = 0;  ///< 29-bit identifier when `extended`, else 11-bit
  bool extended = true;
  bool remote = false;
  std::uint8_t len = 0;  ///< 0..8
  std::array<std::uint8_t, 8> data{};
  HostTime received{};  ///< host stamp of reception (unset for frames being sent)
  /// The host's own frame, echoed back once it was on the wire (SocketCAN's MSG_CONFIRM): its
  /// `received` stamp is when transmission completed, the instant a command really left.
  bool echo = false;

  [[nodiscard]] std::span<const std::uint8_t> payload() const { return {data.data(), len}; }
};

/// A receive filter: a frame passes when (frame.id & mask) == (id & mask) and its format matches.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = true;

  [[nodiscard]] bool accepts(const CanFrame& f) const { return f.extended == extended && (f.id & mask) == (id & mask); }
};

/// The controller's fault confinement state (ISO 11898-1): error counters past 96 warn, past 127 the
/// node only sends passive error flags, past 255 it leaves the bus until it is restarted.
enum class BusState { active, warning, passive, bus_off };

const char* to_string(BusState s);

}  // namespace timerig::can
