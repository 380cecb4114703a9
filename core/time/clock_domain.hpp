#pragma once
// Clock domains are tag types. A Timestamp is parameterised by its domain so that stamps of two
// domains cannot be subtracted or compared: the only way across is a ClockModel, which
// says how the two clocks relate.

#include <string_view>

namespace timerig::domain {

/// The canonical clock of the bench: the host's CLOCK_MONOTONIC (or its simulated stand-in).
struct Host {
  static constexpr std::string_view name = "host";
};
/// The rig board's free-running hardware timer, extended past its wrap.
struct Rig {
  static constexpr std::string_view name = "rig";
};
/// A camera's embedded (sensor/device) clock.
struct Camera {
  static constexpr std::string_view name = "camera";
};
/// GPS time as disciplined by the receiver (PPS edges fall on its whole seconds).
struct Gps {
  static constexpr std::string_view name = "gps";
};
/// The simulated world's true time: ground truth that only mocks may read.
struct Sim {
  static constexpr std::string_view name = "sim";
};

}  // namespace timerig::domain
