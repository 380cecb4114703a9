// DroneCAN encoding against frames built by hand from the public DSDL definitions: each field's
// bits are written out below from the v0 rules (little-endian value, partial last byte in its high
// bits, laid MSB first), not produced by the code under test.

#include <catch2/catch.hpp>

#include <cmath>

#include "drivers/can/dronecan/bit_stream.hpp"
#include "drivers/can/dronecan/esc_link.hpp"
#include "drivers/can/dronecan/esc_messages.hpp"
#include "drivers/can/dronecan/transfer.hpp"
#include "drivers/can/dronecan/transfer_crc.hpp"
#include "drivers/can/mock/mock_can_bus.hpp"

using namespace timerig;
using namespace timerig::can;
using namespace timerig::can::dronecan;

namespace {
CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> bytes, std::int64_t stamp_ns = 0) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  f.received = HostTime::from_ns(stamp_ns);
  return f;
}
std::vector<std::uint8_t> bytes_of(const CanFrame& f) { return {f.data.begin(), f.data.begin() + f.len}; }

// esc.Status {error_count 0x01020304, voltage 16.5 V, current 2.0 A, temperature 300 K, rpm -1234,
// power_rating_pct 37, esc_index 3}:
//   04 03 02 01 | 20 4C | 00 40 | B0 5C           uint32 LE, three float16 LE (IEEE half)
//   int18 -1234 = 0x3FB2E: 00101110 11111011 11   uint7 37: 0100101   uint5 3: 00011
//   -> 2E FB D2 8C (last byte padded with zeros)
const std::vector<std::uint8_t> kStatusPayload = {0x04, 0x03, 0x02, 0x01, 0x20, 0x4C, 0x00,
                                                  0x40, 0xB0, 0x5C, 0x2E, 0xFB, 0xD2, 0x8C};
// CRC-16-CCITT (0x1021, init 0xFFFF) over the signature's 8 LE bytes then the payload, computed
// independently with Python's binascii.crc_hqx.
constexpr std::uint16_t kStatusCrc = 0x848C;
// Priority 16, message 1034, source node 11.
constexpr std::uint32_t kStatusId = (16U << 24U) | (1034U << 8U) | 11U;
}  // namespace

TEST_CASE("dronecan: CRC-16-CCITT check value and the transfer CRC seed") {
  TransferCrc crc(kEscStatusSignature);
  crc.add(kStatusPayload);
  CHECK(crc.value() == kStatusCrc);
}

TEST_CASE("dronecan: 29-bit identifier and tail byte layout") {
  const FrameId id{.priority = 16, .data_type_id = 1034, .source_node_id = 11};
  CHECK(encode_frame_id(id) == kStatusId);
  const FrameId back = decode_frame_id(kStatusId);
  CHECK(back.priority == 16);
  CHECK(back.data_type_id == 1034);
  CHECK(back.source_node_id == 11);
  CHECK_FALSE(back.service);
  // A service frame: GetNodeInfo (1) request from 10 to 42 has bit 7 and bit 15 set.
  const FrameId svc{.priority = 30,
                    .service = true,
                    .data_type_id = 1,
                    .source_node_id = 10,
                    .request = true,
                    .destination_node_id = 42};
  CHECK(encode_frame_id(svc) == ((30U << 24U) | (1U << 16U) | (1U << 15U) | (42U << 8U) | (1U << 7U) | 10U));
  CHECK(encode_tail({.start = true, .end = false, .toggle = true, .transfer_id = 7}) == 0xA7);
  const TailByte t = decode_tail(0x47);
  CHECK((!t.start && t.end && !t.toggle && t.transfer_id == 7));
}

TEST_CASE("dronecan: RawCommand matches the hand-built single frame") {
  // cmd = [8191, 0, -8192, 1], int14 each, tail array optimisation (no length prefix):
  //   8191  = 0x1FFF -> 11111111 011111
  //   0              -> 00000000 000000
  //   -8192 = 0x2000 -> 00000000 100000
  //   1              -> 00000001 000000      => FF 7C 00 00 08 00 40
  const RawCommand m{{8191, 0, -8192, 1}};
  const auto payload = encode(m);
  CHECK(payload == std::vector<std::uint8_t>{0xFF, 0x7C, 0x00, 0x00, 0x08, 0x00, 0x40});
  const auto frames = encode_message_transfer({.priority = 0, .data_type_id = 1030, .source_node_id = 100},
                                              kRawCommandSignature, 0, payload);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].id == 0x00040664U);  // priority 0, type 1030 = 0x406, node 100
  CHECK(bytes_of(frames[0]) == std::vector<std::uint8_t>{0xFF, 0x7C, 0x00, 0x00, 0x08, 0x00, 0x40, 0xC0});
  const auto back = decode_raw_command(payload);
  REQUIRE(back);
  CHECK(back->cmd == m.cmd);
  // Out-of-range values saturate to int14; throttle maps 1.0 to 8191.
  CHECK(decode_raw_command(encode(RawCommand{{30000, -30000}}))->cmd == std::vector<std::int16_t>{8191, -8192});
  CHECK(throttle_to_raw(1.0) == 8191);
  CHECK(throttle_to_raw(0.5) == 4096);
}

TEST_CASE("dronecan: esc.Status multi-frame transfer matches the hand-built frames and decodes") {
  const EscStatus s{.error_count = 0x01020304,
                    .voltage = 16.5F,
                    .current = 2.0F,
                    .temperature_k = 300.0F,
                    .rpm = -1234,
                    .power_rating_pct = 37,
                    .esc_index = 3};
  CHECK(encode(s) == kStatusPayload);
  const auto frames = encode_message_transfer({.priority = 16, .data_type_id = 1034, .source_node_id = 11},
                                              kEscStatusSignature, 7, kStatusPayload);
  REQUIRE(frames.size() == 3);
  CHECK(bytes_of(frames[0]) == std::vector<std::uint8_t>{0x8C, 0x84, 0x04, 0x03, 0x02, 0x01, 0x20, 0x87});
  CHECK(bytes_of(frames[1]) == std::vector<std::uint8_t>{0x4C, 0x00, 0x40, 0xB0, 0x5C, 0x2E, 0xFB, 0x27});
  CHECK(bytes_of(frames[2]) == std::vector<std::uint8_t>{0xD2, 0x8C, 0x47});

  TransferReassembler r;
  r.accept(kEscStatusId, kEscStatusSignature);
  CHECK_FALSE(r.push(frame(kStatusId, bytes_of(frames[0]), 100)));
  CHECK_FALSE(r.push(frame(kStatusId, bytes_of(frames[1]), 200)));
  const auto t = r.push(frame(kStatusId, bytes_of(frames[2]), 300));
  REQUIRE(t);
  CHECK(t->received.ns() == 300);  // complete when its last frame arrived
  CHECK(t->first_frame_received.ns() == 100);
  CHECK(t->transfer_id == 7);
  const auto d = decode_esc_status(t->payload);
  REQUIRE(d);
  CHECK(d->error_count == 0x01020304U);
  CHECK(d->voltage == 16.5F);
  CHECK(d->current == 2.0F);
  CHECK(d->temperature_k == 300.0F);
  CHECK(d->rpm == -1234);
  CHECK(d->power_rating_pct == 37);
  CHECK(d->esc_index == 3);
}

TEST_CASE("dronecan: the reassembler rejects corrupt, reordered and foreign frames") {
  const auto frames = encode_message_transfer({.priority = 16, .data_type_id = 1034, .source_node_id = 11},
                                              kEscStatusSignature, 7, kStatusPayload);
  TransferReassembler r;
  r.accept(kEscStatusId, kEscStatusSignature);
  SECTION("a flipped payload bit fails the CRC") {
    auto bad = frames[1];
    bad.data[3] ^= 0x10;
    r.push(frames[0]);
    r.push(bad);
    CHECK_FALSE(r.push(frames[2]));
    CHECK(r.counters().crc_errors == 1);
  }
  SECTION("a repeated middle frame (a retransmission) is dropped by its toggle bit") {
    r.push(frames[0]);
    r.push(frames[1]);
    CHECK_FALSE(r.push(frames[1]));
    CHECK(r.counters().toggle_errors == 1);
    const auto t = r.push(frames[2]);
    REQUIRE(t);
    CHECK(t->payload == kStatusPayload);
  }
  SECTION("frames out of order do not complete a transfer") {
    r.push(frames[0]);
    CHECK_FALSE(r.push(frames[2]));
    CHECK_FALSE(r.push(frames[1]));
    CHECK(r.counters().transfers == 0);
  }
  SECTION("a frame of a data type nobody registered is ignored") {
    auto other = frames[0];
    other.id = encode_frame_id({.priority = 16, .data_type_id = 341, .source_node_id = 11});  // NodeStatus
    CHECK_FALSE(r.push(other));
    CHECK(r.counters().ignored == 1);
  }
  SECTION("a continuation without its start is dropped") {
    CHECK_FALSE(r.push(frames[1]));
    CHECK_FALSE(r.push(frames[2]));
    CHECK(r.counters().transfers == 0);
  }
}

TEST_CASE("dronecan: eight-motor RawCommand spans three frames and survives the round trip") {
  RawCommand m;
  for (int i = 0; i < 8; ++i) {
    m.cmd.push_back(static_cast<std::int16_t>(1000 * i - 3000));
  }
  const auto payload = encode(m);
  CHECK(payload.size() == 14);  // 8 x 14 bits
  const auto frames = encode_message_transfer({.priority = 0, .data_type_id = 1030, .source_node_id = 100},
                                              kRawCommandSignature, 31, payload);
  CHECK(frames.size() == 3);
  TransferReassembler r;
  r.accept(kRawCommandId, kRawCommandSignature);
  std::optional<Transfer> t;
  for (const auto& f : frames) {
    t = r.push(f);
  }
  REQUIRE(t);
  CHECK(decode_raw_command(t->payload)->cmd == m.cmd);
}

TEST_CASE("dronecan: float16 conversions round to nearest and saturate to infinity") {
  CHECK(float_to_half(1.0F) == 0x3C00);
  CHECK(float_to_half(-2.0F) == 0xC000);
  CHECK(float_to_half(65504.0F) == 0x7BFF);
  CHECK(float_to_half(1e6F) == 0x7C00);
  CHECK(float_to_half(5.9604645e-8F) == 0x0001);  // smallest subnormal
  CHECK(half_to_float(0x3555) == Approx(0.333251953125));
  CHECK(std::isnan(half_to_float(float_to_half(std::nanf("")))));
  for (float v : {0.0F, 0.5F, 12.25F, 300.0F, 16.8F, -7.125F}) {
    CHECK(half_to_float(float_to_half(v)) == Approx(v).epsilon(1e-3));
  }
}

TEST_CASE("esc link: decodes esc.Status from the bus with its receive stamp and sees its own command on the wire") {
  sim::SimWorld world(1);
  MockCanBus bus(world);
  std::vector<CanFrame> seen_by_escs;
  const int node = bus.attach([&](const CanFrame& f) { seen_by_escs.push_back(f); });
  EscLink link(bus, 100);
  link.command({0.5, 0.0, 1.0, 0.25});
  world.scheduler().run_for(milliseconds(1));
  REQUIRE(seen_by_escs.size() == 1);
  CHECK(decode_raw_command(seen_by_escs[0].payload().first(7))->cmd == std::vector<std::int16_t>{4096, 0, 8191, 2048});
  for (const auto& f : encode_message_transfer({.priority = 16, .data_type_id = 1034, .source_node_id = 11},
                                               kEscStatusSignature, 7, kStatusPayload)) {
    bus.node_send(node, f);
  }
  world.scheduler().run_for(milliseconds(2));
  std::vector<EscTelemetry> got;
  link.poll([&](const EscTelemetry& t) { got.push_back(t); });
  REQUIRE(got.size() == 1);
  CHECK(got[0].node_id == 11);
  CHECK(got[0].esc_index == 3);
  CHECK(got[0].rpm == -1234);
  CHECK(got[0].temperature_c == Approx(26.85));
  // Three frames, each its wire time after the previous, all after our command's frame.
  CHECK(got[0].received > HostTime::from_ns(1'000'000));
  REQUIRE(link.on_wire(0));
  CHECK(link.on_wire(0)->ns() == bus.wire_time(seen_by_escs[0]).count());
}
