#include "drivers/can/can_frame.hpp"

namespace timerig::can {

const char* to_string(BusState s) {
  switch (s) {
    case BusState::active:
      return "error-active";
    case BusState::warning:
      return "error-warning";
    case BusState::passive:
      return "error-passive";
    case BusState::bus_off:
      return "bus-off";
  }
  return "unknown";
}

}  // namespace timerig::can
