// The SocketCAN backend on a scripted socket: this kernel has no CAN, so the system calls the
// backend makes are answered by a script that plays what a CAN controller and its driver deliver
// (frames with kernel stamps and drop counters, error frames, a full transmit queue, a refused
// socket option).

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <cstring>
#include <deque>
#include <optional>
#include <set>
#include <utility>

#include "core/errors.hpp"
#include "drivers/can/socketcan/socketcan_bus.hpp"

using namespace timerig;
using namespace timerig::can;

namespace {

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kRealtimeOffset = 1'700'000'000 * kS;

class ManualClock final : public HostClock {
 public:
  [[nodiscard]] HostTime now() const override { return t; }
  HostTime t = HostTime::from_ns(50 * kS);
};

/// CLOCK_REALTIME against the manual host clock, with an offset the test can step.
class SteppableRealtime final : public RealtimeClock {
 public:
  explicit SteppableRealtime(const ManualClock& host, std::int64_t* offset) : host_(host), offset_(offset) {}
  [[nodiscard]] RealtimeReading read() const override { return {host_.now(), Duration{*offset_}}; }

 private:
  const ManualClock& host_;
  std::int64_t* offset_;
};

/// One thing the kernel hands the backend's recvmsg.
struct Incoming {
  can_frame frame{};
  std::optional<std::int64_t> realtime_ns;  ///< SO_TIMESTAMPNS control message
  std::optional<std::uint32_t> drops;       ///< SO_RXQ_OVFL control message
  int flags = 0;                            ///< msg_flags (MSG_CONFIRM for an own frame's echo)
};

struct Script {
  std::deque<Incoming> incoming;
  std::deque<int> send_errors;    ///< errno of each next send (0: it goes)
  int fail_all_sends_with = 0;    ///< once send_errors runs out (0: sends go)
  std::set<int> refused_options;  ///< setsockopt names answered with EPERM
  std::set<int> enabled_options;
  std::vector<can_frame> sent;
  int pauses = 0;
  ManualClock* clock = nullptr;
  /// How far the host clock moves during one of the backend's pauses before a retried send.
  Duration pause_length = microseconds(200);
};

class ScriptedCanSocket final : public CanSocket {
 public:
  explicit ScriptedCanSocket(Script* script) : s_(script) {}

  int set_option(int level, int name, const void* /*value*/, socklen_t /*size*/) override {
    if (s_->refused_options.count(name) != 0) {
      errno = EPERM;
      return -1;
    }
    if (level == SOL_SOCKET || level == SOL_CAN_RAW) {
      s_->enabled_options.insert(name);
    }
    return 0;
  }

  ssize_t receive(msghdr* msg) override {
    if (s_->incoming.empty()) {
      errno = EAGAIN;
      return -1;
    }
    const Incoming in = s_->incoming.front();
    s_->incoming.pop_front();
    std::memcpy(msg->msg_iov[0].iov_base, &in.frame, sizeof in.frame);
    std::size_t used = 0;
    auto* control = static_cast<char*>(msg->msg_control);
    const auto add = [&](int type, const void* data, std::size_t size) {
      REQUIRE(used + CMSG_SPACE(size) <= msg->msg_controllen);
      auto* c = reinterpret_cast<cmsghdr*>(control + used);
      c->cmsg_level = SOL_SOCKET;
      c->cmsg_type = type;
      c->cmsg_len = CMSG_LEN(size);
      std::memcpy(CMSG_DATA(c), data, size);
      used += CMSG_SPACE(size);
    };
    if (in.realtime_ns) {
      const timespec ts{static_cast<time_t>(*in.realtime_ns / kS), static_cast<long>(*in.realtime_ns % kS)};
      add(SO_TIMESTAMPNS, &ts, sizeof ts);
    }
    if (in.drops) {
      add(SO_RXQ_OVFL, &*in.drops, sizeof *in.drops);
    }
    msg->msg_controllen = used;
    msg->msg_flags = in.flags;
    return static_cast<ssize_t>(sizeof in.frame);
  }

  ssize_t send(const void* frame, std::size_t size) override {
    int err = s_->fail_all_sends_with;
    if (!s_->send_errors.empty()) {
      err = s_->send_errors.front();
      s_->send_errors.pop_front();
    }
    if (err != 0) {
      errno = err;
      return -1;
    }
    can_frame f{};
    std::memcpy(&f, frame, sizeof f);
    s_->sent.push_back(f);
    return static_cast<ssize_t>(size);
  }

  bool wait_readable(Duration /*timeout*/) override { return !s_->incoming.empty(); }

  void pause_before_retry(Duration at_most) override {
    ++s_->pauses;
    s_->clock->t += std::min(at_most, s_->pause_length);
  }

 private:
  Script* s_;
};

struct Fixture {
  ManualClock clock;
  std::int64_t realtime_offset = kRealtimeOffset;
  Script script;
  Fixture() { script.clock = &clock; }
  SocketCanBus open(SocketCanOptions options = {}) {
    return SocketCanBus(options, std::make_unique<ScriptedCanSocket>(&script), clock,
                        std::make_unique<SteppableRealtime>(clock, &realtime_offset));
  }
};

Incoming data_frame(std::uint32_t id, std::int64_t host_ns, std::int64_t offset,
                    std::optional<std::uint32_t> drops = {}) {
  Incoming in;
  in.frame.can_id = id | CAN_EFF_FLAG;
  in.frame.len = 2;
  in.frame.data[0] = 0xAB;
  in.realtime_ns = host_ns + offset;
  in.drops = drops;
  return in;
}

Incoming error_frame(std::uint32_t class_bits, std::uint8_t ctrl = 0) {
  Incoming in;
  in.frame.can_id = CAN_ERR_FLAG | class_bits;
  in.frame.len = CAN_ERR_DLC;
  in.frame.data[1] = ctrl;
  in.realtime_ns = kRealtimeOffset;
  return in;
}

}  // namespace

TEST_CASE("socketcan: every socket option is set and checked; a refused one is an error naming it") {
  {
    Fixture f;
    auto bus = f.open();
    CHECK(f.script.enabled_options ==
          std::set<int>{SO_TIMESTAMPNS, SO_RXQ_OVFL, CAN_RAW_RECV_OWN_MSGS, CAN_RAW_ERR_FILTER});
  }
  const std::pair<int, const char*> options[] = {{SO_TIMESTAMPNS, "SO_TIMESTAMPNS"},
                                                 {SO_RXQ_OVFL, "SO_RXQ_OVFL"},
                                                 {CAN_RAW_RECV_OWN_MSGS, "CAN_RAW_RECV_OWN_MSGS"},
                                                 {CAN_RAW_ERR_FILTER, "CAN_RAW_ERR_FILTER"}};
  for (const auto& [option, name] : options) {
    CAPTURE(name);
    Fixture f;
    f.script.refused_options = {option};
    // Without kernel stamps a frame would carry the time it was read: never a silent fall-back.
    CHECK_THROWS_WITH(f.open(SocketCanOptions{.interface = "can1"}),
                      Catch::Contains("can1") && Catch::Contains(name) && Catch::Contains(std::strerror(EPERM)));
  }
  Fixture f;
  auto bus = f.open();
  f.script.refused_options = {CAN_RAW_FILTER};
  CHECK_THROWS_AS(bus.set_filters({CanFilter{.id = 1, .mask = 1}}), DeviceError);
}

TEST_CASE("socketcan: receive drops the socket's SO_RXQ_OVFL counter reports are counted in dropped") {
  Fixture f;
  auto bus = f.open();
  const std::int64_t t = 60 * kS;
  for (const std::uint32_t drops : {0U, 0U, 3U, 3U, 7U}) {
    f.script.incoming.push_back(data_frame(0x100, t, kRealtimeOffset, drops));
  }
  bus.pump(milliseconds(5));
  CHECK(bus.counters().frames_received == 5);
  CHECK(bus.counters().dropped == 7);
  // The kernel's counter is 32 bits and wraps: the count keeps going.
  f.script.incoming.push_back(data_frame(0x100, t, kRealtimeOffset, 0xFFFFFFFEU));
  f.script.incoming.push_back(data_frame(0x100, t, kRealtimeOffset, 2U));
  bus.pump(milliseconds(5));
  CHECK(bus.counters().dropped == 0xFFFFFFFEULL + 4);
}

TEST_CASE("socketcan: kernel stamps on CLOCK_REALTIME stay on the canonical clock across a step and a leap second") {
  Fixture f;
  auto bus = f.open();
  // Frames every 10 ms of host time; the realtime clock steps +2 s after the 3rd and back 1 s (a
  // leap second) after the 6th. Each pump reads the realtime clock around the frames it reads.
  std::vector<HostTime> truth;
  for (int i = 0; i < 9; ++i) {
    if (i == 3) {
      f.realtime_offset += 2 * kS;
    }
    if (i == 6) {
      f.realtime_offset -= kS;
    }
    f.clock.t += milliseconds(10);
    truth.push_back(f.clock.t - microseconds(300));  // queued 300 µs before the pump read it
    f.script.incoming.push_back(
        data_frame(0x200 + static_cast<std::uint32_t>(i), truth.back().ns(), f.realtime_offset));
    bus.pump(milliseconds(5));
  }
  for (std::size_t i = 0; i < truth.size(); ++i) {
    CAPTURE(i);
    const auto frame = bus.receive();
    REQUIRE(frame);
    CHECK(frame->id == 0x200 + i);
    CHECK(frame->received == truth[i]);
  }
}

TEST_CASE("socketcan: an own frame's echo (MSG_CONFIRM) is flagged with its kernel stamp") {
  Fixture f;
  auto bus = f.open();
  auto echo = data_frame(0x123, 70 * kS, kRealtimeOffset);
  echo.flags = MSG_CONFIRM;
  f.script.incoming.push_back(echo);
  f.script.incoming.push_back(data_frame(0x124, 70 * kS + 1000, kRealtimeOffset));
  f.clock.t = HostTime::from_ns(70 * kS + 5000);
  bus.pump(milliseconds(1));
  const auto first = bus.receive();
  const auto second = bus.receive();
  REQUIRE((first && second));
  CHECK(first->echo);
  CHECK(first->received.ns() == 70 * kS);
  CHECK_FALSE(second->echo);
  CHECK(second->received.ns() == 70 * kS + 1000);
  CHECK_FALSE(bus.receive());
}

TEST_CASE("socketcan: a full transmit queue is retried within the send deadline, never dropped") {
  Fixture f;
  auto bus = f.open(SocketCanOptions{.interface = "can0", .send_timeout = milliseconds(10)});
  CanFrame frame;
  frame.id = 0x7;
  frame.len = 1;
  frame.data[0] = 42;
  f.script.send_errors = {ENOBUFS, ENOBUFS, EAGAIN, ENOBUFS};
  const HostTime start = f.clock.now();
  bus.send(frame);
  REQUIRE(f.script.sent.size() == 1);
  CHECK(f.script.sent[0].data[0] == 42);
  CHECK(f.script.pauses == 4);
  CHECK(f.clock.now() - start == microseconds(800));
  CHECK(bus.counters().frames_sent == 1);
  CHECK(bus.counters().dropped == 0);

  // A queue that never drains: the frame waits out its deadline, then the send is an error.
  f.script.fail_all_sends_with = ENOBUFS;
  const HostTime stuck = f.clock.now();
  CHECK_THROWS_WITH(bus.send(frame), Catch::Contains("transmit queue stayed full for 10.0 ms"));
  CHECK(f.clock.now() - stuck >= milliseconds(10));
  CHECK(f.clock.now() - stuck < milliseconds(10) + microseconds(200));
  CHECK(f.script.sent.size() == 1);
  CHECK(bus.counters().frames_sent == 1);

  // Any other error is not retried.
  f.script.fail_all_sends_with = 0;
  f.script.send_errors = {ENETDOWN};
  const int pauses = f.script.pauses;
  try {
    bus.send(frame);
    FAIL("a send on a downed interface must throw");
  } catch (const DeviceError& e) {
    CHECK(e.lost());
  }
  CHECK(f.script.pauses == pauses);
}

TEST_CASE("socketcan: error frames move the controller state; bus-off refuses to send until restarted") {
  Fixture f;
  auto bus = f.open();
  CanFrame frame;
  frame.id = 0x55;
  frame.len = 0;
  const auto state_after = [&](Incoming in) {
    f.script.incoming.push_back(in);
    bus.pump(milliseconds(1));
    return bus.state();
  };
  CHECK(bus.state() == BusState::active);
  CHECK(state_after(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING)) == BusState::warning);
  CHECK(state_after(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE)) == BusState::passive);
  bus.send(frame);  // an error-passive node still sends
  CHECK(state_after(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE)) == BusState::active);
  CHECK(state_after(error_frame(CAN_ERR_BUSOFF)) == BusState::bus_off);
  try {
    bus.send(frame);
    FAIL("a bus-off controller must refuse to send");
  } catch (const DeviceError& e) {
    CHECK(e.lost());
    CHECK_THAT(e.what(), Catch::Contains("bus-off"));
  }
  CHECK(state_after(error_frame(CAN_ERR_RESTARTED)) == BusState::active);
  bus.send(frame);
  CHECK(f.script.sent.size() == 2);
  CHECK(bus.counters().error_frames == 5);
  CHECK(bus.counters().frames_received == 0);  // error frames are not data
  CHECK_FALSE(bus.receive());
}
