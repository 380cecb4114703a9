#include "drivers/can/dronecan/esc_link.hpp"

namespace timerig::can::dronecan {

EscLink::EscLink(CanBus& bus, std::uint8_t local_node_id, std::uint8_t priority)
    : bus_(bus), node_id_(local_node_id), priority_(priority) {
  reassembler_.accept(kEscStatusId, kEscStatusSignature);
  // Only esc.Status messages and the echoes of our own RawCommand reach us: data type id in bits
  // 23..8, message (bit 7 clear), and for RawCommand our source node id.
  const std::uint32_t type_mask = (0xFFFFU << 8U) | 0x80U;
  bus_.set_filters(
      {CanFilter{.id = static_cast<std::uint32_t>(kEscStatusId) << 8U, .mask = type_mask},
       CanFilter{.id = (static_cast<std::uint32_t>(kRawCommandId) << 8U) | node_id_, .mask = type_mask | 0x7FU}});
}

void EscLink::command(const std::vector<double>& throttle) {
  RawCommand m;
  for (const double t : throttle) {
    m.cmd.push_back(throttle_to_raw(t));
  }
  const auto payload = encode(m);
  const FrameId id{.priority = priority_, .data_type_id = kRawCommandId, .source_node_id = node_id_};
  for (const auto& f : encode_message_transfer(id, kRawCommandSignature, transfer_id_, payload)) {
    bus_.send(f);
  }
  on_wire_[transfer_id_].reset();
  transfer_id_ = static_cast<std::uint8_t>((transfer_id_ + 1U) & 0x1FU);
  ++commands_sent_;
}

void EscLink::poll(const std::function<void(const EscTelemetry&)>& on_status) {
  while (auto frame = bus_.receive()) {
    if (frame->echo) {
      const FrameId id = decode_frame_id(frame->id);
      const TailByte tail = decode_tail(frame->data[frame->len == 0 ? 0 : frame->len - 1]);
      if (!id.service && id.data_type_id == kRawCommandId && tail.end) {
        last_on_wire_ = frame->received;
        on_wire_[tail.transfer_id] = frame->received;
      }
      continue;
    }
    auto transfer = reassembler_.push(*frame);
    if (!transfer || transfer->id.data_type_id != kEscStatusId) {
      continue;
    }
    const auto status = decode_esc_status(transfer->payload);
    if (!status) {
      continue;
    }
    // A transfer of more than 7 bytes carries its payload and a 2-byte CRC, 7 bytes a frame.
    const std::size_t bytes = transfer->payload.size();
    const auto frames = static_cast<std::int64_t>(bytes <= 7 ? 1 : (bytes + 2 + 6) / 7);
    const Duration frame_time =
        frames > 1 ? (transfer->received - transfer->first_frame_received) / (frames - 1) : Duration{0};
    on_status(EscTelemetry{.node_id = transfer->id.source_node_id,
                           .esc_index = status->esc_index,
                           .rpm = static_cast<double>(status->rpm),
                           .voltage_v = status->voltage,
                           .current_a = status->current,
                           .temperature_c = static_cast<double>(status->temperature_k) - 273.15,
                           .error_count = status->error_count,
                           .power_rating_pct = status->power_rating_pct,
                           .received = transfer->received,
                           .transfer_start = transfer->first_frame_received - frame_time});
  }
}

}  // namespace timerig::can::dronecan
