// Trigger sync on real devices end to end: the rig firmware in QEMU fires the camera trigger line
// (its output channel, scheduled in rig time through the clock sync over the emulated serial link)
// while an Aravis camera set to `trigger: line0` streams. Aravis' fake camera has no trigger input
// that QEMU's pin could reach, so frames are not matched here (the mock bench proves matching);
// what is checked is the hardware-trigger path itself: every trigger fired on schedule and reported
// on the canonical clock, the camera configured for its Line0 input and streaming meanwhile.

#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include "core/config/bench.hpp"
#include "core/runtime/runtime.hpp"
#include "procedures/trigger_sync/aravis_acquisition.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;

TEST_CASE("qemu rig fires an Aravis camera's Line0 trigger on schedule, on the canonical clock") {
  const auto bench = config::Bench::parse(config::ConfigNode::from_string(
      std::string("bench: qemu-trigger\nrig:\n  driver: qemu\n  converge_us: 1000\n  firmware: ") +
          TIMERIG_QEMU_FIRMWARE +
          "\ncamera: {driver: aravis, model: aravis-fake, device: Fake_1, trigger: line0, exposure_us: 1000}\n"
          "trigger: {driver: rig, channel: 0}\n",
      "qemu-trigger.yaml"));
  RealRuntime runtime;
  trigger_sync::TriggerSyncOptions options;
  options.triggers = 20;
  options.rate_hz = 10;
  const HostTime started = runtime.now();
  const auto a = trigger_sync::acquire_aravis(runtime, bench, options);
  CHECK(a.backend == "aravis:Fake_1:line0:rig:out0");
  CHECK_FALSE(a.rig_serial.empty());
  REQUIRE(a.triggers.size() == 20);
  std::vector<double> spacing_ms;
  for (std::size_t i = 0; i < a.triggers.size(); ++i) {
    CAPTURE(i);
    CHECK(a.triggers[i].reported);  // the emulated serial link loses nothing
    CHECK(started < a.triggers[i].fired);
    CHECK(a.triggers[i].fired < runtime.now());
    if (i > 0) {
      spacing_ms.push_back(to_seconds(a.triggers[i].fired - a.triggers[i - 1].fired) * 1e3);
      CHECK(a.triggers[i - 1].fired < a.triggers[i].fired);
    }
  }
  // Scheduled 100 ms apart in rig time: a host that stalls QEMU may fire one late (and the next
  // closer), but the rig's timer keeps the schedule.
  std::sort(spacing_ms.begin(), spacing_ms.end());
  CHECK(spacing_ms[spacing_ms.size() / 2] == Approx(100.0).margin(2.0));
  CHECK_FALSE(a.frames.empty());  // the camera streamed while the rig fired
  for (std::size_t i = 1; i < a.frames.size(); ++i) {
    CHECK(a.frames[i - 1].arrival <= a.frames[i].arrival);
  }
}
