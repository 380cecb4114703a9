// The real STM32F4 firmware image (the QEMU build of the same port and core as the board) under
// qemu-system-arm -M netduinoplus2, driven over its serial link and its qtest GPIO inputs. Ground
// truth comes from outside the firmware: the host's clock, the edges the test itself injects, the
// requests it sent.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

#include "rig/sync/robust_estimator.hpp"
#include "tests/rig/qemu/qemu_firmware_harness.hpp"

using namespace timerig;
using namespace timerig::rig::protocol;
using timerig::test::QemuFirmware;

namespace {

constexpr std::uint64_t kWrap32 = 1ULL << 32U;
constexpr unsigned kPpsGpio = 0;         // PA0 -> EXTI0 -> input channel 0
constexpr unsigned kPhotodiodeGpio = 1;  // PA1 -> EXTI1 -> input channel 1

RigTime rig_time(std::uint64_t ticks) { return RigTime::from_ns(static_cast<std::int64_t>(ticks) * 1000); }

std::uint64_t now_ticks(QemuFirmware& fw) { return fw.status().now_ticks; }

/// Lets `d` pass while the serial link keeps being read. Edges injected closer together than the
/// emulated CPU gets to run merge in QEMU's interrupt controller (a loaded host runs it late).
void pause(QemuFirmware& fw, Duration d) {
  const HostTime until = fw.clock().now() + d;
  while (fw.clock().now() < until) fw.wait_for(MsgType::status, until - fw.clock().now());
}

void configure_input(QemuFirmware& fw, std::uint8_t channel, std::uint8_t edges) {
  fw.send(ConfigureInput{channel, edges});
  REQUIRE(fw.wait_message<Ack>().has_value());
}

}  // namespace

TEST_CASE("qemu firmware: boots, announces itself, and answers hello with its identity") {
  QemuFirmware fw;
  const auto boot = fw.wait_message<Identify>();
  REQUIRE(boot.has_value());
  CHECK(boot->nonce == 0);  // the unsolicited announcement after boot
  CHECK(std::string(boot->serial, strnlen(boot->serial, sizeof boot->serial)) == "QEMU-F405");
  CHECK(boot->boot_counter >= 1);
  CHECK(boot->timer_hz == 1'000'000);
  CHECK(boot->counter_bits == 32);
  CHECK(boot->output_channels == 2);
  CHECK(boot->input_channels == 2);
  CHECK(boot->fw_major == TIMERIG_FW_MAJOR);
  CHECK(boot->fw_minor == TIMERIG_FW_MINOR);

  fw.send(Hello{0xA5A5'1234u});
  const auto id = fw.wait_message<Identify>();
  REQUIRE(id.has_value());
  CHECK(id->nonce == 0xA5A5'1234u);
  CHECK(id->boot_counter == boot->boot_counter);
  CHECK(id->now_ticks > boot->now_ticks);
}

TEST_CASE("qemu firmware: 200 timesync exchanges converge, the uncertainty covering the observed scatter") {
  QemuFirmware fw;
  REQUIRE(fw.wait_message<Identify>().has_value());
  // The robust estimator, published as converged at 1 ms: QEMU's link (115200 baud, a vCPU that a
  // loaded host deschedules) has round trips of 4-100 ms, so the sim rig's 15 us gate is not the
  // question here; convergence and an honest uncertainty are.
  rig::RobustConfig config;
  config.converge_sigma = milliseconds(1);
  auto estimator = std::make_unique<rig::RobustEstimator>(config);
  std::vector<rig::SyncExchange> exchanges;
  for (int i = 0; i < 200; ++i) {
    HostTime t1, t4;
    const auto r = fw.timesync(t1, t4);
    REQUIRE(r.has_value());
    REQUIRE(r->t3_ticks >= r->t2_ticks);
    const rig::SyncExchange x{t1, rig_time(r->t2_ticks), rig_time(r->t3_ticks), t4};
    exchanges.push_back(x);
    estimator->add(x);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const HostTime end = exchanges.back().t4;
  const auto estimate = estimator->estimate(end);
  std::vector<double> rtt_ms;
  for (const auto& x : exchanges) rtt_ms.push_back(to_milliseconds(x.rtt()));
  std::sort(rtt_ms.begin(), rtt_ms.end());
  INFO("rtt min/median/max ms: " << rtt_ms.front() << " / " << rtt_ms[rtt_ms.size() / 2] << " / " << rtt_ms.back());
  INFO("drift ppm: " << estimate.model.rate_ppm() << ", uncertainty us: " << to_microseconds(estimate.uncertainty));
  REQUIRE_FALSE(estimate.empty);
  CHECK(estimate.converged);
  // The emulated timer follows the host clock: the fitted drift is small (QEMU + a loaded host).
  CHECK(std::abs(estimate.model.rate_ppm()) < 2000.0);

  // Every exchange bounds the true offset: it lies between T2 - T1 and T3 - T4 (no message arrives
  // before it is sent). The estimate, widened by its 3-sigma uncertainty, must meet that bound for
  // (nearly) every exchange of the last half: an uncertainty that covers what was observed.
  int consistent = 0;
  int checked = 0;
  for (std::size_t i = exchanges.size() / 2; i < exchanges.size(); ++i) {
    const auto& x = exchanges[i];
    const auto at = x.midpoint();
    const double predicted_us = to_microseconds(estimate.model.offset_at(at));
    const double lo_us = to_microseconds(x.t3.since_epoch() - x.t4.since_epoch());
    const double hi_us = to_microseconds(x.t2.since_epoch() - x.t1.since_epoch());
    const double slack_us = 3.0 * to_microseconds(estimator->estimate(at).uncertainty) + 50.0;
    ++checked;
    if (predicted_us >= lo_us - slack_us && predicted_us <= hi_us + slack_us) ++consistent;
  }
  INFO(consistent << " of " << checked << " exchanges consistent with the estimate");
  CHECK(consistent >= checked * 95 / 100);
}

TEST_CASE("qemu firmware: scheduled pulses fire in order at their requested rig times") {
  QemuFirmware fw;
  REQUIRE(fw.wait_message<Identify>().has_value());
  // Far enough ahead that every request is in before the first is due, even on a slow link.
  const std::uint64_t start = now_ticks(fw) + 500'000;
  constexpr int kPulses = 12;
  for (int i = 0; i < kPulses; ++i) {
    SchedulePulse p{};
    p.pulse_id = 100 + i;
    p.at_ticks = start + 20'000ULL * i;
    p.width_ticks = 2'000;
    p.channel = static_cast<std::uint8_t>(i % 2);
    p.polarity = static_cast<std::uint8_t>(i % 3 == 0 ? Polarity::active_low : Polarity::active_high);
    fw.send(p);
    REQUIRE(fw.wait_message<Ack>().has_value());
  }
  std::vector<PulseFired> fired;
  for (int i = 0; i < kPulses; ++i) {
    auto f = fw.wait_message<PulseFired>(seconds(3));
    REQUIRE(f.has_value());
    fired.push_back(*f);
  }
  // Reports of two channels that fired between two polls of the core come in channel order; what
  // must hold is that every pulse fired, and that the achieved stamps keep the requested order.
  std::sort(fired.begin(), fired.end(),
            [](const PulseFired& a, const PulseFired& b) { return a.pulse_id < b.pulse_id; });
  for (int i = 1; i < kPulses; ++i) CHECK(fired[i].fired_ticks >= fired[i - 1].fired_ticks);
  int on_time = 0;
  std::string lateness;
  for (int i = 0; i < kPulses; ++i) {
    const auto& f = fired[i];
    lateness += std::to_string(static_cast<std::int64_t>(f.fired_ticks - (start + 20'000ULL * i))) + " ";
    INFO("pulse " << f.pulse_id << " fired " << static_cast<std::int64_t>(f.fired_ticks - (start + 20'000ULL * i))
                  << " ticks after its request, width " << f.width_ticks);
    CHECK(f.pulse_id == static_cast<std::uint32_t>(100 + i));  // each one reported, once
    CHECK(f.channel == i % 2);
    CHECK((f.flags & kPulseCancelled) == 0);
    // A host that stalls QEMU for longer than the pulse spacing makes the next one armed late: the
    // rig says so, and the stamp it reports is then really past the request.
    if ((f.flags & kPulseLate) != 0) CHECK(f.fired_ticks > start + 20'000ULL * i);
    CHECK(f.fired_ticks >= start + 20'000ULL * i);  // never early
    CHECK(f.fired_ticks < start + 20'000ULL * i + 200'000);
    CHECK(f.width_ticks >= 2'000);  // a late pulse keeps its width
    if (f.fired_ticks - (start + 20'000ULL * i) <= 100 && f.width_ticks <= 2'100) ++on_time;
  }
  // The QEMU build's compares are checked by the main loop; a host that deschedules QEMU makes some
  // late (reported as achieved, never hidden). On an idle host they are within 100 us; on a CI
  // machine running several builds at once (load 13 on 2 cores here) the median lateness reaches
  // 10-20 ms, so the bound checked is 50 ms.
  std::vector<std::uint64_t> late;
  for (int i = 0; i < kPulses; ++i) late.push_back(fired[i].fired_ticks - (start + 20'000ULL * i));
  std::sort(late.begin(), late.end());
  INFO(on_time << " of " << kPulses << " within 100 us; lateness in ticks: " << lateness);
  CHECK(late[late.size() / 2] < 50'000);
}

TEST_CASE("qemu firmware: 50 injected edges are all logged with monotonic stamps") {
  QemuFirmware fw;
  REQUIRE(fw.wait_message<Identify>().has_value());
  configure_input(fw, 0, static_cast<std::uint8_t>(Edge::rising));
  // Each pulse ends only once the rig has reported its edge (or 2 s went by): two rising edges the
  // emulated CPU did not get to in between are one EXTI interrupt, and a loaded host can stall QEMU
  // for longer than any fixed pause. An edge the firmware loses still shows: its wait times out
  // and the count comes up short.
  std::vector<HostTime> injected;
  std::vector<EdgeEvent> edges;
  for (int i = 0; i < 50; ++i) {
    injected.push_back(fw.clock().now());
    fw.machine().set_gpio_input(kPpsGpio, true);
    if (auto e = fw.wait_message<EdgeEvent>(seconds(2))) edges.push_back(*e);
    pause(fw, milliseconds(4));
    fw.machine().set_gpio_input(kPpsGpio, false);
    pause(fw, milliseconds(4));
  }
  for (const auto& late : fw.drain<EdgeEvent>()) edges.push_back(late);
  REQUIRE(edges.size() == 50);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    CHECK(edges[i].channel == 0);
    CHECK(edges[i].edge == static_cast<std::uint8_t>(Edge::rising));
    CHECK(edges[i].dropped == 0);
    CHECK(edges[i].edge_seq == edges[0].edge_seq + i);
    if (i > 0) CHECK(edges[i].stamp_ticks > edges[i - 1].stamp_ticks);
  }
  // The rig's stamps span what the host's injection spanned (same clock underneath, give or take a
  // descheduled QEMU at either end).
  const double rig_span_ms = static_cast<double>(edges.back().stamp_ticks - edges.front().stamp_ticks) / 1000.0;
  const double host_span_ms = to_milliseconds(injected.back() - injected.front());
  INFO("rig span " << rig_span_ms << " ms, host span " << host_span_ms << " ms");
  CHECK(std::abs(rig_span_ms - host_span_ms) < 0.05 * host_span_ms + 10.0);
  // With both edges enabled, a pulse gives its rising and its falling edge, in that order.
  // (The falling edge waits for the rising one's report: both would share one pending interrupt.)
  configure_input(fw, 0, kEdgesBoth);
  std::vector<EdgeEvent> both;
  fw.machine().set_gpio_input(kPpsGpio, true);
  if (auto e = fw.wait_message<EdgeEvent>(seconds(2))) both.push_back(*e);
  fw.machine().set_gpio_input(kPpsGpio, false);
  for (const auto& e : fw.drain<EdgeEvent>()) both.push_back(e);
  REQUIRE(both.size() == 2);
  CHECK(both[0].edge == static_cast<std::uint8_t>(Edge::rising));
  CHECK(both[1].edge == static_cast<std::uint8_t>(Edge::falling));
  CHECK(both[1].stamp_ticks >= both[0].stamp_ticks);
}

TEST_CASE("qemu firmware: an edge flood overflows the edge log and the loss is reported") {
  QemuFirmware fw(TIMERIG_QEMU_FIRMWARE_SLOW_LINK);
  const auto id = fw.wait_message<Identify>();
  REQUIRE(id.has_value());
  configure_input(fw, 0, static_cast<std::uint8_t>(Edge::rising));
  configure_input(fw, 1, static_cast<std::uint8_t>(Edge::rising));
  // Pulses on both inputs, interleaved, each level change sent as soon as QEMU acknowledged the
  // last, in rounds until the rig reports a loss (at most 6 s): faster than the link (the QEMU image
  // with a 19200-baud link, ~70 edge reports a second) carries their reports away, so the 256-entry
  // log must overflow. Interleaving gives the emulated CPU four commands' time to take
  // each line's interrupt; a line's edges any closer merge in QEMU's interrupt controller.
  int flood_pulses = 0;
  std::vector<EdgeEvent> edges;
  const HostTime give_up = fw.clock().now() + seconds(6);
  while (fw.clock().now() < give_up) {
    for (int i = 0; i < 100; ++i, flood_pulses += 2) {
      fw.machine().set_gpio_input(kPpsGpio, true);
      fw.machine().set_gpio_input(kPhotodiodeGpio, true);
      fw.machine().set_gpio_input(kPpsGpio, false);
      fw.machine().set_gpio_input(kPhotodiodeGpio, false);
    }
    // What has arrived so far; the last report carries the cumulative drop count.
    while (auto e = fw.wait_message<EdgeEvent>(Duration::zero())) edges.push_back(*e);
    if (!edges.empty() && edges.back().dropped > 0) break;
  }
  const auto rest = fw.drain<EdgeEvent>(milliseconds(500));
  edges.insert(edges.end(), rest.begin(), rest.end());
  const Status status = fw.status();
  INFO("pulses " << flood_pulses << ", events " << edges.size() << ", dropped " << status.edges_dropped
                 << ", log capacity " << id->edge_log_capacity);
  REQUIRE(!edges.empty());
  CHECK(status.edges_dropped > 0);
  CHECK(edges.size() + status.edges_dropped <= static_cast<std::size_t>(flood_pulses));
  CHECK(edges.size() >= id->edge_log_capacity);
  // The cumulative drop count rides on the events, so the host sees where the gap was.
  CHECK(edges.back().dropped == status.edges_dropped);
  for (std::size_t i = 1; i < edges.size(); ++i) {
    CHECK(edges[i].edge_seq == static_cast<std::uint16_t>(edges[i - 1].edge_seq + 1));
    CHECK(edges[i].stamp_ticks >= edges[i - 1].stamp_ticks);
  }
  // Still alive and answering after the flood.
  fw.send(Hello{7});
  CHECK(fw.wait_message<Identify>().has_value());
}

TEST_CASE("qemu firmware: the counter wrap is carried in timesync stamps, pulses and edges") {
  QemuFirmware fw;
  REQUIRE(fw.wait_message<Identify>().has_value());
  configure_input(fw, 0, static_cast<std::uint8_t>(Edge::rising));
  // Start 3 s before the 32-bit hardware counter wraps (a slow host needs some of that to get the
  // next requests through).
  const std::uint64_t start = kWrap32 - 3'000'000;
  fw.send(SetCounter{start});
  REQUIRE(fw.wait_message<Ack>().has_value());
  // A pulse armed before the wrap, due after it.
  SchedulePulse p{};
  p.pulse_id = 1;
  p.at_ticks = kWrap32 + 500'000;
  p.width_ticks = 1'000;
  p.channel = 0;
  fw.send(p);
  REQUIRE(fw.wait_message<Ack>().has_value());

  HostTime first_t1, first_t4;
  std::uint64_t first_t2 = 0;
  std::uint64_t last_t2 = 0;
  HostTime last_t1, last_t4;
  bool crossed = false;
  while (true) {
    HostTime t1, t4;
    const auto r = fw.timesync(t1, t4);
    REQUIRE(r.has_value());
    if (first_t2 == 0) {
      first_t2 = r->t2_ticks;
      first_t1 = t1;
      first_t4 = t4;
    }
    CHECK(r->t2_ticks > last_t2);  // monotonic through the wrap
    last_t2 = r->t2_ticks;
    last_t1 = t1;
    last_t4 = t4;
    crossed = r->t2_ticks > kWrap32 + 600'000;
    if (crossed || to_seconds(t1 - first_t1) > 8.0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  REQUIRE(crossed);
  CHECK(first_t2 >= start);
  CHECK(first_t2 < kWrap32);
  // Rig ticks elapsed across the wrap match host time elapsed (no lost or doubled 2^32): each T2
  // lies between its request's T1 and T4, so the rig's span lies between the host's inner and
  // outer spans (1 % for the emulated clock's rate).
  const double rig_s = static_cast<double>(last_t2 - first_t2) / 1e6;
  const double host_inner_s = to_seconds(last_t1 - first_t4);
  const double host_outer_s = to_seconds(last_t4 - first_t1);
  INFO("rig span " << rig_s << " s, host spans " << host_inner_s << " .. " << host_outer_s << " s");
  CHECK(rig_s >= host_inner_s * 0.99 - 0.001);
  CHECK(rig_s <= host_outer_s * 1.01 + 0.001);

  const auto fired = fw.wait_message<PulseFired>(seconds(3));
  REQUIRE(fired.has_value());
  CHECK(fired->pulse_id == 1);
  CHECK(fired->fired_ticks >= kWrap32 + 500'000);
  CHECK(fired->fired_ticks < kWrap32 + 700'000);  // QEMU may be stalled by a loaded host

  fw.machine().set_gpio_input(kPpsGpio, true);
  fw.machine().set_gpio_input(kPpsGpio, false);
  const auto edge = fw.wait_message<EdgeEvent>();
  REQUIRE(edge.has_value());
  CHECK(edge->stamp_ticks > kWrap32);
  CHECK(edge->stamp_ticks < kWrap32 + 10'000'000);
}

TEST_CASE("qemu firmware: garbage and truncated frames get error replies and no crash") {
  QemuFirmware fw;
  REQUIRE(fw.wait_message<Identify>().has_value());
  auto expect_error = [&fw](ErrorCode code) {
    const auto e = fw.wait_message<Error>();
    REQUIRE(e.has_value());
    CHECK(static_cast<ErrorCode>(e->code) == code);
  };
  // Random bytes (a zero inside a COBS block's reach: malformed stuffing).
  fw.send_bytes({0x05, 0x41, 0x42, 0x00});
  expect_error(ErrorCode::bad_cobs);
  // Well-stuffed but shorter than a header and CRC.
  fw.send_bytes({0x04, 0x01, 0x01, 0x01, 0x00});
  expect_error(ErrorCode::truncated);
  // A valid hello with one byte flipped.
  std::uint8_t wire[kMaxWireFrame];
  std::size_t n = encode_message(Hello{42}, 1, wire, sizeof wire);
  std::vector<std::uint8_t> corrupted(wire, wire + n);
  corrupted[5] ^= 0x01;
  if (corrupted[5] == 0) corrupted[5] = 0x7F;
  fw.send_bytes(corrupted);
  expect_error(ErrorCode::bad_crc);
  // Longer than any frame before its delimiter.
  std::vector<std::uint8_t> oversized(200, 0x33);
  oversized.push_back(0);
  fw.send_bytes(oversized);
  expect_error(ErrorCode::oversized);
  // A truncated frame: the first half of a hello, then the next delimiter.
  n = encode_message(Hello{43}, 2, wire, sizeof wire);
  std::vector<std::uint8_t> half(wire, wire + n / 2);
  half.push_back(0);
  fw.send_bytes(half);
  const auto e = fw.wait_message<Error>();
  REQUIRE(e.has_value());
  CHECK((e->code == static_cast<std::uint8_t>(ErrorCode::bad_crc) ||
         e->code == static_cast<std::uint8_t>(ErrorCode::bad_cobs) ||
         e->code == static_cast<std::uint8_t>(ErrorCode::truncated)));
  // A well-formed frame of a type the rig does not take.
  const std::uint8_t payload[4] = {1, 2, 3, 4};
  n = encode_raw_frame(0x7E, 3, payload, sizeof payload, wire, sizeof wire);
  fw.send_bytes(std::vector<std::uint8_t>(wire, wire + n));
  expect_error(ErrorCode::unknown_type);

  // Still the same boot, still answering, and every rejected frame counted.
  fw.send(Hello{44});
  const auto id = fw.wait_message<Identify>();
  REQUIRE(id.has_value());
  CHECK(id->nonce == 44);
  CHECK(fw.status().frames_rejected == 6);
}
