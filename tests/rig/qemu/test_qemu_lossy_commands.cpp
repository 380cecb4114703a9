// Commands lost on the way to the real firmware, and answers lost on the way back. The QEMU image
// behind a link that drops bytes host -> rig (a command then arrives mangled, is rejected, and must
// be sent again) and then one that drops each command's first acknowledgement (the command ran; its
// repeat must be answered without running again). Every pulse must be reported exactly once.

#include <catch2/catch.hpp>

#include <set>

#include "core/runtime/runtime.hpp"
#include "rig/host/rig_client.hpp"
#include "rig/qemu/qemu_link.hpp"
#include "tests/support/faulty_link.hpp"

using namespace timerig;

namespace {

/// Schedules `n` pulses 20 ms apart from 300 ms after now (rig time from a status round trip) and
/// returns their ids.
std::set<std::uint32_t> schedule_pulses(rig::host::RigClient& client, Runtime& runtime, int n) {
  const auto status = client.status(seconds(3));
  REQUIRE(status.has_value());
  const RigTime now = client.ticks_to_rig(status->now_ticks);
  std::set<std::uint32_t> ids;
  for (int i = 0; i < n; ++i) {
    ids.insert(client.schedule_pulse(static_cast<std::uint8_t>(i % 2), now + milliseconds(300 + 20 * i),
                                     microseconds(500), rig::protocol::Polarity::active_high,
                                     runtime.now() + seconds(3)));
  }
  return ids;
}

void expect_each_reported_once(rig::host::RigClient& client, const std::set<std::uint32_t>& ids) {
  std::multiset<std::uint32_t> reported;
  for (const auto& p : client.take_pulses()) {
    CHECK_FALSE(p.cancelled);
    reported.insert(p.pulse_id);
  }
  for (const auto id : ids) {
    INFO("pulse " << id);
    CHECK(reported.count(id) == 1);
  }
  CHECK(reported.size() == ids.size());
}

}  // namespace

TEST_CASE("qemu rig: commands through a link that drops bytes, then acknowledgements, are retried and run once") {
  RealRuntime runtime;
  rig::host::QemuOptions options;
  options.firmware = TIMERIG_QEMU_FIRMWARE;
  rig::host::QemuLink qemu(options, runtime.clock());
  test::FaultyLink link(qemu, 11);
  auto pump = runtime.add_pump([&link](Duration max_wait) { link.poll(max_wait); });
  rig::host::RigClient client(link, runtime);
  client.hello(milliseconds(500), 10);

  // Host -> rig bytes dropped: a 20-byte command arrives whole only four times in five.
  link.host_to_rig_byte_loss = 0.01;
  client.configure_input(0, static_cast<std::uint8_t>(rig::protocol::Edge::rising), seconds(3));
  client.configure_input(1, rig::protocol::kEdgesBoth, seconds(3));
  const auto first = schedule_pulses(client, runtime, 12);
  runtime.wait_for(milliseconds(1200));
  link.host_to_rig_byte_loss = 0.0;
  expect_each_reported_once(client, first);
  CHECK(link.bytes_dropped() > 0);

  // Each command's first acknowledgement dropped: it ran, and its repeat must not run again.
  link.drop_from_rig = test::drop_first_ack_of_each_command();
  const auto repeats_before = client.status(seconds(3));
  REQUIRE(repeats_before.has_value());
  client.configure_input(0, rig::protocol::kEdgesBoth, seconds(3));
  const auto second = schedule_pulses(client, runtime, 12);
  runtime.wait_for(milliseconds(1200));
  link.drop_from_rig = nullptr;
  expect_each_reported_once(client, second);
  CHECK(link.frames_dropped() == 13);

  const auto status = client.status(seconds(3));
  REQUIRE(status.has_value());
  CHECK(+status->frames_rejected > 0);  // the mangled commands of the first part
  CHECK(+status->commands_repeated - +repeats_before->commands_repeated >= 13);
  CHECK(+status->pulses_pending == 0);
  CHECK(client.stats().commands_expired == 0);
  CHECK(client.commands_pending() == 0);
}
