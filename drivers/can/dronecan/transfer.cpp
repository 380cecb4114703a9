#include "drivers/can/dronecan/transfer.hpp"

#include <algorithm>

#include "drivers/can/dronecan/transfer_crc.hpp"

namespace timerig::can::dronecan {

std::uint32_t encode_frame_id(const FrameId& id) {
  std::uint32_t v = (static_cast<std::uint32_t>(id.priority) & 0x1FU) << 24U;
  v |= static_cast<std::uint32_t>(id.source_node_id) & 0x7FU;
  if (!id.service) {
    v |= static_cast<std::uint32_t>(id.data_type_id) << 8U;
  } else {
    v |= (static_cast<std::uint32_t>(id.data_type_id) & 0xFFU) << 16U;
    v |= (id.request ? 1U : 0U) << 15U;
    v |= (static_cast<std::uint32_t>(id.destination_node_id) & 0x7FU) << 8U;
    v |= 1U << 7U;
  }
  return v;
}

FrameId decode_frame_id(std::uint32_t can_id) {
  FrameId id;
  id.priority = static_cast<std::uint8_t>((can_id >> 24U) & 0x1FU);
  id.source_node_id = static_cast<std::uint8_t>(can_id & 0x7FU);
  id.service = ((can_id >> 7U) & 1U) != 0U;
  if (!id.service) {
    id.data_type_id = static_cast<std::uint16_t>((can_id >> 8U) & 0xFFFFU);
  } else {
    id.data_type_id = static_cast<std::uint16_t>((can_id >> 16U) & 0xFFU);
    id.request = ((can_id >> 15U) & 1U) != 0U;
    id.destination_node_id = static_cast<std::uint8_t>((can_id >> 8U) & 0x7FU);
  }
  return id;
}

std::uint8_t encode_tail(const TailByte& t) {
  return static_cast<std::uint8_t>((t.start ? 0x80U : 0U) | (t.end ? 0x40U : 0U) | (t.toggle ? 0x20U : 0U) |
                                   (t.transfer_id & 0x1FU));
}

TailByte decode_tail(std::uint8_t byte) {
  return {.start = (byte & 0x80U) != 0U,
          .end = (byte & 0x40U) != 0U,
          .toggle = (byte & 0x20U) != 0U,
          .transfer_id = static_cast<std::uint8_t>(byte & 0x1FU)};
}

std::vector<CanFrame> encode_message_transfer(const FrameId& id, std::uint64_t data_type_signature,
                                              std::uint8_t transfer_id, std::span<const std::uint8_t> payload) {
  FrameId msg = id;
  msg.service = false;
  const std::uint32_t can_id = encode_frame_id(msg);
  std::vector<CanFrame> frames;
  auto make = [&](std::span<const std::uint8_t> chunk, TailByte tail) {
    CanFrame f;
    f.id = can_id;
    f.extended = true;
    std::copy(chunk.begin(), chunk.end(), f.data.begin());
    f.data[chunk.size()] = encode_tail(tail);
    f.len = static_cast<std::uint8_t>(chunk.size() + 1);
    frames.push_back(f);
  };
  const std::uint8_t tid = transfer_id & 0x1FU;
  if (payload.size() <= 7) {
    make(payload, {.start = true, .end = true, .toggle = false, .transfer_id = tid});
    return frames;
  }
  TransferCrc crc(data_type_signature);
  crc.add(payload);
  std::vector<std::uint8_t> stream;
  stream.reserve(payload.size() + 2);
  stream.push_back(static_cast<std::uint8_t>(crc.value() & 0xFFU));
  stream.push_back(static_cast<std::uint8_t>(crc.value() >> 8U));
  stream.insert(stream.end(), payload.begin(), payload.end());
  bool toggle = false;
  for (std::size_t off = 0; off < stream.size(); off += 7) {
    const std::size_t n = std::min<std::size_t>(7, stream.size() - off);
    make(std::span(stream).subspan(off, n),
         {.start = off == 0, .end = off + n == stream.size(), .toggle = toggle, .transfer_id = tid});
    toggle = !toggle;
  }
  return frames;
}

std::optional<Transfer> TransferReassembler::push(const CanFrame& frame) {
  if (!frame.extended || frame.remote || frame.len < 1 || frame.len > 8) {
    ++counters_.malformed;
    return std::nullopt;
  }
  const FrameId id = decode_frame_id(frame.id);
  if (id.service) {
    ++counters_.ignored;
    return std::nullopt;
  }
  const auto sig = signatures_.find(id.data_type_id);
  if (sig == signatures_.end()) {
    ++counters_.ignored;
    return std::nullopt;
  }
  const TailByte tail = decode_tail(frame.data[frame.len - 1]);
  const auto data = std::span<const std::uint8_t>(frame.data.data(), frame.len - 1U);
  State& st = states_[{id.source_node_id, id.data_type_id}];

  if (tail.start && tail.end) {  // single-frame transfer
    if (tail.toggle) {
      ++counters_.toggle_errors;
      return std::nullopt;
    }
    st.active = false;
    ++counters_.transfers;
    return Transfer{id, tail.transfer_id, {data.begin(), data.end()}, frame.received, frame.received};
  }
  if (tail.start) {
    // A new transfer replaces any unfinished one from the same source: the old one cannot complete.
    if (tail.toggle || frame.len != 8) {
      ++counters_.malformed;
      st.active = false;
      return std::nullopt;
    }
    st.active = true;
    st.transfer_id = tail.transfer_id;
    st.next_toggle = true;
    st.expected_crc = static_cast<std::uint16_t>(data[0] | (data[1] << 8U));
    st.payload.assign(data.begin() + 2, data.end());
    st.first_frame_received = frame.received;
    return std::nullopt;
  }
  if (!st.active || tail.transfer_id != st.transfer_id || tail.toggle != st.next_toggle) {
    ++counters_.toggle_errors;
    return std::nullopt;
  }
  if (!tail.end && frame.len != 8) {
    ++counters_.malformed;
    st.active = false;
    return std::nullopt;
  }
  st.payload.insert(st.payload.end(), data.begin(), data.end());
  st.next_toggle = !st.next_toggle;
  if (!tail.end) {
    return std::nullopt;
  }
  st.active = false;
  TransferCrc crc(sig->second);
  crc.add(st.payload);
  if (crc.value() != st.expected_crc) {
    ++counters_.crc_errors;
    return std::nullopt;
  }
  ++counters_.transfers;
  return Transfer{id, st.transfer_id, std::move(st.payload), st.first_frame_received, frame.received};
}

}  // namespace timerig::can::dronecan
