#pragma once
// The host's side of a DroneCAN ESC network: broadcasts RawCommand (one throttle per ESC index)
// and turns the ESCs' esc.Status transfers into telemetry samples stamped with the receive stamp
// of the frame that completed them. esc.Status carries no timestamp of its own, so that stamp is
// all the host knows of when the value was true.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "drivers/can/can_bus.hpp"
#include "drivers/can/dronecan/esc_messages.hpp"
#include "drivers/can/dronecan/transfer.hpp"

namespace timerig::can::dronecan {

struct EscTelemetry {
  std::uint8_t node_id = 0;
  std::uint8_t esc_index = 0;
  double rpm = 0;
  double voltage_v = 0;
  double current_a = 0;
  double temperature_c = 0;
  std::uint32_t error_count = 0;
  int power_rating_pct = 0;
  HostTime received{};  ///< the transfer's last frame
  /// When the transfer began on the wire: its first frame's stamp less one frame's wire time
  /// (the frames of a multi-frame transfer follow each other). The ESC sent it then or, on a busy
  /// bus, a little earlier.
  HostTime transfer_start{};
};

class EscLink {
 public:
  /// `local_node_id` is the node id RawCommand is sent from (1..127).
  EscLink(CanBus& bus, std::uint8_t local_node_id, std::uint8_t priority = kPriorityHighest);

  /// Broadcasts one RawCommand; throttle[i] (0..1, negative = reverse) drives ESC index i.
  void command(const std::vector<double>& throttle);
  /// Drains the bus, calling `on_status` for every esc.Status received.
  void poll(const std::function<void(const EscTelemetry&)>& on_status);
  /// When the last frame of the latest RawCommand whose echo came back was on the wire: the
  /// instant the ESCs could act on it (unset until an echo arrived).
  [[nodiscard]] std::optional<HostTime> last_command_on_wire() const { return last_on_wire_; }
  /// Transfer id the next RawCommand will carry.
  [[nodiscard]] std::uint8_t next_transfer_id() const { return transfer_id_; }
  /// When the RawCommand with transfer id `tid` was on the wire, once its echo came back.
  [[nodiscard]] std::optional<HostTime> on_wire(std::uint8_t tid) const { return on_wire_[tid & 0x1FU]; }

  [[nodiscard]] const ReassemblyCounters& counters() const { return reassembler_.counters(); }
  [[nodiscard]] std::uint64_t commands_sent() const { return commands_sent_; }

 private:
  CanBus& bus_;
  std::uint8_t node_id_;
  std::uint8_t priority_;
  std::uint8_t transfer_id_ = 0;
  std::uint64_t commands_sent_ = 0;
  TransferReassembler reassembler_;
  std::optional<HostTime> last_on_wire_;
  std::array<std::optional<HostTime>, 32> on_wire_{};
};

}  // namespace timerig::can::dronecan
