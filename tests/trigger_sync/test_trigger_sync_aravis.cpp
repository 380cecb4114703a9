#include <arv.h>

#include <catch2/catch.hpp>

#include <optional>

#include "core/errors.hpp"
#include "core/runtime/runtime.hpp"
#include "procedures/trigger_sync/aravis_triggered_stream.hpp"

#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/schema.hpp"

using namespace timerig;

TEST_CASE("trigger sync against the Aravis fake camera matches every frame to its trigger") {
  Session session(
      SessionOptions{.bench_path = test::source_path("fixtures/benches/aravis-fake.yaml"), .out_dir = "/tmp"});
  REQUIRE_FALSE(session.runtime().simulated());
  trigger_sync::TriggerSyncOptions o;
  o.triggers = 40;
  o.rate_hz = 20;
  o.match.max_latency = milliseconds(45);
  const auto rec = trigger_sync::run_trigger_sync(session, o).to_json();
  const auto& r = rec["results"];
  CHECK(r["triggers"] == 40);
  CHECK(r["frames"] == 40);
  CHECK(r["matched"] == 40);
  CHECK(r["dropped_frames"] == 0);
  CHECK(r["unmatched_frames"] == 0);
  CHECK(r["resyncs"] == 0);
  CHECK(r["camera_clock"]["stamp"] == "exposure_start");
  CHECK(test::validate_record_json(rec, "trigger-sync-aravis") == 0);
}

TEST_CASE("trigger sync's Aravis stream: a camera that stops answering (control-lost) is a lost device") {
  const auto bench = config::Bench::load(test::source_path("fixtures/benches/aravis-fake.yaml"));
  RealRuntime runtime;
  trigger_sync::TriggeredStream stream(bench.device("camera"), "Software");
  stream.start();
  // Before the loss a trigger gives its frame.
  std::optional<trigger_sync::TriggeredFrame> frame;
  for (int attempt = 0; attempt < 5 && !frame; ++attempt) {
    stream.software_trigger();
    frame = stream.pop(milliseconds(200), runtime);
  }
  REQUIRE(frame.has_value());
  // What Aravis emits from its heartbeat when a GigE camera is unplugged or powered off.
  g_signal_emit_by_name(arv_camera_get_device(stream.native()), "control-lost");
  const auto expect_lost = [](const auto& action) {
    try {
      action();
      FAIL("an Aravis call after control-lost must throw");
    } catch (const DeviceError& e) {
      CHECK(e.lost());
      CHECK_THAT(std::string(e.what()), Catch::Contains("Fake_1") && Catch::Contains("stopped answering"));
    }
  };
  expect_lost([&] { (void)stream.pop(milliseconds(50), runtime); });
  expect_lost([&] { stream.software_trigger(); });
}
