// The firmware core on a fake HAL: counter extension across wraps, timesync stamps, pulse
// scheduling (on time, late, far ahead, full queue), the edge log and its overflow count, identify
// with the boot counter, and error replies to garbage.

#include <catch2/catch.hpp>

#include "rig/firmware/core/counter_extender.hpp"
#include "rig/firmware/core/firmware_core.hpp"
#include "tests/rig/firmware/fake_hal.hpp"

using namespace timerig::rig;
using namespace timerig::rig::protocol;
using firmware::CounterExtender;
using firmware::FirmwareCore;
using testing::FakeHal;
using testing::request;

namespace {
constexpr std::uint64_t kWrap32 = 1ULL << 32U;

void send(FirmwareCore& core, FakeHal& hal, const std::vector<std::uint8_t>& bytes) {
  core.on_rx(bytes.data(), bytes.size(), hal.counter());
}

template <class Msg>
std::vector<Msg> messages(const std::vector<Frame>& frames) {
  std::vector<Msg> out;
  for (const auto& f : frames) {
    Msg m{};
    if (f.get(m)) {
      out.push_back(m);
    }
  }
  return out;
}
}  // namespace

TEST_CASE("counter extension stays monotonic across many wraps of 32- and 16-bit counters") {
  for (const std::uint8_t bits : {32, 16}) {
    CounterExtender ext(bits);
    const std::uint64_t period = 1ULL << bits;
    const std::uint64_t step = period / 3 + 7;  // less than half a period per reading
    std::uint64_t truth = period - 2 * step;
    ext.set(truth, static_cast<std::uint32_t>(truth & (period - 1)));
    for (int i = 0; i < 20; ++i) {
      truth += step;
      const auto raw = static_cast<std::uint32_t>(truth & (period - 1));
      REQUIRE(ext.update(raw) == truth);
      // Stamps a little before and after the reading land on the right side of the wrap.
      for (const std::int64_t d : {-1000LL, -1LL, 0LL, 1LL, 999LL}) {
        const std::uint64_t stamp = truth + static_cast<std::uint64_t>(d);
        REQUIRE(ext.extend(static_cast<std::uint32_t>(stamp & (period - 1))) == stamp);
      }
    }
    REQUIRE(truth > 5 * period);
  }
}

TEST_CASE("hello is answered with identify; boot announces itself with the boot counter") {
  FakeHal hal;
  hal.boots = 7;
  hal.raw = 1234;
  FirmwareCore core(hal, {1, 2, 3});
  core.boot();
  auto ids = messages<Identify>(hal.take_frames());
  REQUIRE(ids.size() == 1);
  REQUIRE(+ids[0].nonce == 0);
  REQUIRE(+ids[0].boot_counter == 7);
  REQUIRE(std::string(ids[0].serial) == "FAKE-1");
  REQUIRE(+ids[0].timer_hz == 1000000);
  REQUIRE(+ids[0].counter_bits == 32);
  REQUIRE(+ids[0].now_ticks == 1234);
  send(core, hal, request(Hello{0xBEEF}, 1));
  ids = messages<Identify>(hal.take_frames());
  REQUIRE(ids.size() == 1);
  REQUIRE(+ids[0].nonce == 0xBEEF);
  REQUIRE(+ids[0].fw_minor == 2);
}

TEST_CASE("timesync stamps receive at arrival and transmit at reply, across a counter wrap") {
  FakeHal hal;
  FirmwareCore core(hal, {});
  // The set-counter hook starts the extended counter 3 s before the 32-bit wrap, at its 5th epoch.
  const std::uint64_t start = 5 * kWrap32 - 3000000;
  send(core, hal, request(SetCounter{start}, 1));
  REQUIRE(messages<Ack>(hal.take_frames()).size() == 1);
  REQUIRE(hal.raw == static_cast<std::uint32_t>(start));
  std::uint64_t last_t3 = 0;
  std::uint64_t truth = start;
  for (int i = 0; i < 6; ++i) {
    hal.raw += 1000000;  // one second passes
    truth += 1000000;
    core.poll();
    const std::uint32_t arrival = hal.raw;
    const auto req = request(TimesyncRequest{1000 + i}, static_cast<std::uint16_t>(i));
    hal.raw += 37;  // the core gets to the bytes a little later
    core.on_rx(req.data(), req.size(), arrival);
    const auto replies = messages<TimesyncResponse>(hal.take_frames());
    REQUIRE(replies.size() == 1);
    const std::uint64_t expect_t2 = truth;
    truth += 37;
    REQUIRE(+replies[0].t1_ns == 1000 + i);
    REQUIRE(+replies[0].t2_ticks == expect_t2);
    REQUIRE(+replies[0].t3_ticks == expect_t2 + 37);
    REQUIRE(+replies[0].t3_ticks > last_t3);
    last_t3 = replies[0].t3_ticks;
  }
  REQUIRE(last_t3 > 5 * kWrap32);
}

TEST_CASE("pulses arm in time order, report their achieved stamps, and late ones are flagged") {
  FakeHal hal;
  FirmwareCore core(hal, {});
  hal.raw = 10000;
  core.poll();
  send(core, hal, request(SchedulePulse{2, 30000, 100, 0, 0}, 1));
  send(core, hal, request(SchedulePulse{1, 20000, 50, 0, 1}, 2));
  REQUIRE(messages<Ack>(hal.take_frames()).size() == 2);
  // Pulse 2 was armed before pulse 1 arrived; pulse 1 waits its turn.
  REQUIRE(hal.armed.at(0).at == 30000);
  hal.raw = 30002;
  core.on_pulse_fired(0, 30000, 100);
  hal.armed.erase(0);
  core.poll();
  auto fired = messages<PulseFired>(hal.take_frames());
  REQUIRE(fired.size() == 1);
  REQUIRE(+fired[0].pulse_id == 2);
  REQUIRE(+fired[0].fired_ticks == 30000);
  REQUIRE(+fired[0].flags == 0);
  // Pulse 1's time has passed: armed at the earliest possible moment, reported late.
  REQUIRE(hal.armed.at(0).at == 30002 + hal.min_lead_ticks());
  REQUIRE(hal.armed.at(0).active_low);
  core.on_pulse_fired(0, hal.armed.at(0).at, 50);
  core.poll();
  fired = messages<PulseFired>(hal.take_frames());
  REQUIRE(fired.size() == 1);
  REQUIRE(+fired[0].pulse_id == 1);
  REQUIRE(+fired[0].flags == kPulseLate);

  SECTION("a pulse more than half a counter period ahead waits until it can be armed unambiguously") {
    hal.armed.clear();
    const std::uint64_t far = kWrap32 + 31000;  // just past the first 32-bit wrap
    send(core, hal, request(SchedulePulse{9, far, 10, 1, 0}, 3));
    REQUIRE(hal.armed.count(1) == 0);
    for (const std::uint64_t now : {30002 + (1ULL << 30U), 30002 + (2ULL << 30U)}) {
      hal.raw = static_cast<std::uint32_t>(now);
      core.poll();
      REQUIRE(hal.armed.count(1) == 0);
    }
    hal.raw = static_cast<std::uint32_t>(30002 + (3ULL << 30U));
    core.poll();
    REQUIRE(hal.armed.at(1).at == static_cast<std::uint32_t>(far));
    hal.raw = static_cast<std::uint32_t>(far + 1);  // past the 32-bit wrap
    core.poll();
    core.on_pulse_fired(1, static_cast<std::uint32_t>(far), 10);
    core.poll();
    fired = messages<PulseFired>(hal.take_frames());
    REQUIRE(fired.size() == 1);
    REQUIRE(+fired[0].fired_ticks == far);
    REQUIRE(far > kWrap32);
  }
  SECTION("bad channel, zero width and a full queue are refused with errors") {
    hal.take_frames();
    send(core, hal, request(SchedulePulse{1, 90000, 10, 7, 0}, 10));
    send(core, hal, request(SchedulePulse{1, 90000, 0, 0, 0}, 11));
    send(core, hal, request(SchedulePulse{1, 90000, 10, 0, 9}, 12));
    auto errors = messages<Error>(hal.take_frames());
    REQUIRE(errors.size() == 3);
    REQUIRE(+errors[0].code == static_cast<std::uint8_t>(ErrorCode::bad_channel));
    REQUIRE(+errors[0].request_seq == 10);
    REQUIRE(+errors[1].code == static_cast<std::uint8_t>(ErrorCode::bad_argument));
    REQUIRE(+errors[2].code == static_cast<std::uint8_t>(ErrorCode::bad_argument));
    int accepted = 0;
    for (std::uint16_t i = 0; i < 40; ++i) {
      send(core, hal, request(SchedulePulse{100U + i, 100000ULL + i * 1000ULL, 10, 1, 0}, i));
    }
    const auto frames = hal.take_frames();
    accepted = static_cast<int>(messages<Ack>(frames).size());
    errors = messages<Error>(frames);
    REQUIRE(accepted == 17);  // one armed + 16 queued
    REQUIRE(errors.size() == 23);
    REQUIRE(+errors[0].code == static_cast<std::uint8_t>(ErrorCode::queue_full));
    // Setting the counter cancels them all, each reported.
    send(core, hal, request(SetCounter{0}, 99));
    fired = messages<PulseFired>(hal.take_frames());
    REQUIRE(fired.size() == 17);
    for (const auto& f : fired) {
      REQUIRE(+f.flags == kPulseCancelled);
    }
    REQUIRE(core.pulses_pending() == 0);
  }
}

TEST_CASE("captured edges are logged, extended across a wrap, and an overflow is counted") {
  FakeHal hal;
  FirmwareCore core(hal, {});
  send(core, hal, request(ConfigureInput{1, static_cast<std::uint8_t>(Edge::rising)}, 1));
  send(core, hal, request(ConfigureInput{5, kEdgesBoth}, 2));
  auto frames = hal.take_frames();
  REQUIRE(messages<Ack>(frames).size() == 1);
  REQUIRE(messages<Error>(frames).at(0).code == static_cast<std::uint8_t>(ErrorCode::bad_channel));
  REQUIRE(hal.capture.at(1) == static_cast<std::uint8_t>(Edge::rising));

  const std::uint64_t start = kWrap32 - 500;
  send(core, hal, request(SetCounter{start}, 3));
  hal.take_frames();
  core.on_capture(1, static_cast<std::uint8_t>(Edge::rising), static_cast<std::uint32_t>(start + 100));
  core.on_capture(1, static_cast<std::uint8_t>(Edge::falling), static_cast<std::uint32_t>(start + 200));  // disabled
  core.on_capture(0, static_cast<std::uint8_t>(Edge::rising), static_cast<std::uint32_t>(start + 300));   // disabled
  core.on_capture(1, static_cast<std::uint8_t>(Edge::rising), static_cast<std::uint32_t>(start + 800));   // wrapped
  hal.raw = static_cast<std::uint32_t>(start + 900);
  core.poll();
  auto edges = messages<EdgeEvent>(hal.take_frames());
  REQUIRE(edges.size() == 2);
  REQUIRE(+edges[0].stamp_ticks == start + 100);
  REQUIRE(+edges[1].stamp_ticks == start + 800);
  REQUIRE(+edges[1].stamp_ticks > kWrap32);
  REQUIRE(+edges[1].edge_seq == +edges[0].edge_seq + 1);
  REQUIRE(+edges[1].dropped == 0);

  // A burst larger than the log before the main loop runs: the excess is dropped and counted.
  for (std::uint32_t i = 0; i < firmware::kEdgeLogCapacity + 44; ++i) {
    core.on_capture(1, static_cast<std::uint8_t>(Edge::rising), static_cast<std::uint32_t>(start + 1000 + i));
  }
  REQUIRE(core.edges_dropped() == 44);
  hal.raw = static_cast<std::uint32_t>(start + 5000);
  core.poll();
  edges = messages<EdgeEvent>(hal.take_frames());
  REQUIRE(edges.size() == firmware::kEdgeLogCapacity);
  REQUIRE(edges.back().dropped == 44);
  REQUIRE(edges.back().stamp_ticks == start + 1000 + firmware::kEdgeLogCapacity - 1);
  send(core, hal, request(StatusRequest{}, 9));
  const auto status = messages<Status>(hal.take_frames());
  REQUIRE(status.size() == 1);
  REQUIRE(+status[0].edges_dropped == 44);
  REQUIRE(+status[0].now_ticks == start + 5000);
}

TEST_CASE("garbage, truncated and misdirected frames get error replies and are counted") {
  FakeHal hal;
  FirmwareCore core(hal, {});
  const std::vector<std::uint8_t> garbage = {0x13, 0x37, 0x42, 0x99, 0x01, 0x00};
  send(core, hal, garbage);
  auto good = request(TimesyncRequest{5}, 4);
  std::vector<std::uint8_t> cut(good.begin(), good.begin() + 6);
  cut.push_back(0);
  send(core, hal, cut);
  send(core, hal, request(Ack{1, 2, 0}, 5));  // a rig -> host message
  std::vector<std::uint8_t> flood(300, 0x11);
  flood.push_back(0);
  send(core, hal, flood);
  send(core, hal, good);  // still answered after all that
  const auto frames = hal.take_frames();
  const auto errors = messages<Error>(frames);
  REQUIRE(errors.size() == 4);
  REQUIRE(+errors[0].request_seq == kUnknownSeq);
  REQUIRE(+errors[2].code == static_cast<std::uint8_t>(ErrorCode::unknown_type));
  REQUIRE(+errors[2].request_seq == 5);
  REQUIRE(+errors[3].code == static_cast<std::uint8_t>(ErrorCode::oversized));
  REQUIRE(messages<TimesyncResponse>(frames).size() == 1);
  REQUIRE(core.frames_rejected() == 4);
  // The rig numbers its own frames consecutively, so the host sees any loss.
  for (std::size_t i = 1; i < frames.size(); ++i) {
    REQUIRE(frames[i].seq == static_cast<std::uint16_t>(frames[i - 1].seq + 1));
  }
}

TEST_CASE("a pulse the hardware fired after its requested time is reported late, with the achieved stamp") {
  FakeHal hal;
  FirmwareCore core(hal, {});
  hal.raw = 1000;
  core.poll();
  send(core, hal, request(SchedulePulse{7, 5000, 100, 1, 0}, 1));
  REQUIRE(hal.armed.at(1).at == 5000);
  hal.raw = 9000;
  core.on_pulse_fired(1, 8000, 100);  // the port found the time passed and fired at once
  hal.armed.clear();
  core.poll();
  const auto fired = messages<PulseFired>(hal.take_frames());
  REQUIRE(fired.size() == 1);
  CHECK(+fired[0].fired_ticks == 8000);
  CHECK(+fired[0].flags == kPulseLate);
  send(core, hal, request(StatusRequest{}, 2));
  const auto status = messages<Status>(hal.take_frames());
  REQUIRE(status.size() == 1);
  CHECK(+status[0].pulses_late == 1);
}

TEST_CASE("a command repeated with its sequence number gets the same answer and does not run twice") {
  FakeHal hal;
  FirmwareCore core(hal, {});
  hal.raw = 1000;
  core.poll();
  const auto configure = request(ConfigureInput{0, static_cast<std::uint8_t>(Edge::rising)}, 5);
  const auto pulse = request(SchedulePulse{42, 50000, 100, 0, 0}, 6);
  const auto load = request(SetCounter{1ULL << 33U}, 7);
  const auto refused = request(SchedulePulse{43, 50000, 100, 9, 0}, 8);  // no output 9
  for (int round = 0; round < 3; ++round) {                              // the first time, then two retries of each
    hal.raw += 1000;                                                     // time passes between the retries
    send(core, hal, configure);
    send(core, hal, pulse);
    send(core, hal, load);
    send(core, hal, refused);
    const auto frames = hal.take_frames();
    const auto acks = messages<Ack>(frames);
    REQUIRE(acks.size() == 3);
    CHECK(+acks[0].request_seq == 5);
    CHECK(+acks[1].request_seq == 6);
    CHECK(+acks[2].request_seq == 7);
    const auto errors = messages<Error>(frames);
    REQUIRE(errors.size() == 1);
    CHECK(+errors[0].request_seq == 8);
    CHECK(+errors[0].code == static_cast<std::uint8_t>(ErrorCode::bad_channel));
    // The load ran once: it cancelled the pulse armed before it, and only then.
    CHECK(messages<PulseFired>(frames).size() == (round == 0 ? 1U : 0U));
  }
  CHECK(hal.configure_calls == 1);
  CHECK(hal.arm_calls == 1);                        // no second pulse
  CHECK(core.pulses_pending() == 0);                // the one pulse was cancelled by the load, not re-queued
  CHECK(core.now_ticks() == (1ULL << 33U) + 2000);  // loaded once: the retries did not set it back
  send(core, hal, request(StatusRequest{}, 9));
  auto status = messages<Status>(hal.take_frames());
  REQUIRE(status.size() == 1);
  CHECK(+status[0].commands_repeated == 8);

  SECTION("a different command under a used sequence number runs") {
    send(core, hal, request(ConfigureInput{1, kEdgesBoth}, 5));
    CHECK(messages<Ack>(hal.take_frames()).size() == 1);
    CHECK(hal.configure_calls == 2);
  }
  SECTION("a hello starts a new session whose commands run afresh") {
    send(core, hal, request(Hello{1}, 0));
    hal.take_frames();
    send(core, hal, configure);
    CHECK(messages<Ack>(hal.take_frames()).size() == 1);
    CHECK(hal.configure_calls == 2);
  }
  SECTION("a sequence number seen 128 commands ago is no longer remembered") {
    send(core, hal, request(ConfigureInput{1, kEdgesBoth}, 5 + kCommandWindow));
    hal.take_frames();
    send(core, hal, configure);  // its slot now holds the newer command
    CHECK(messages<Ack>(hal.take_frames()).size() == 1);
    CHECK(hal.configure_calls == 3);
  }
}

TEST_CASE("edges lost in the capture hardware count into the edges dropped; identify and status name the clock") {
  FakeHal hal;
  hal.clock = ClockSource::internal_rc;
  FirmwareCore core(hal, {});
  core.boot();
  auto ids = messages<Identify>(hal.take_frames());
  REQUIRE(ids.size() == 1);
  CHECK(+ids[0].clock_source == static_cast<std::uint8_t>(ClockSource::internal_rc));
  send(core, hal, request(ConfigureInput{0, static_cast<std::uint8_t>(Edge::rising)}, 1));
  hal.take_frames();
  core.on_capture_lost(0, 2);
  core.on_capture_lost(1, 5);  // input 1 is not enabled: nothing it says counts
  core.on_capture(0, static_cast<std::uint8_t>(Edge::rising), 1234);
  core.poll();
  const auto edges = messages<EdgeEvent>(hal.take_frames());
  REQUIRE(edges.size() == 1);
  CHECK(+edges[0].dropped == 2);
  send(core, hal, request(StatusRequest{}, 2));
  const auto status = messages<Status>(hal.take_frames());
  REQUIRE(status.size() == 1);
  CHECK(+status[0].edges_dropped == 2);
  CHECK(+status[0].capture_lost == 2);
  CHECK(+status[0].clock_source == static_cast<std::uint8_t>(ClockSource::internal_rc));
}
