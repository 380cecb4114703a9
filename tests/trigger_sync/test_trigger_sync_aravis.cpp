#include <catch2/catch.hpp>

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
