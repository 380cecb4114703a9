#include <arv.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <optional>
#include <vector>

#include "core/errors.hpp"
#include "core/runtime/runtime.hpp"
#include "drivers/camera/aravis/aravis_camera.hpp"
#include "procedures/trigger_sync/camera_acquisition.hpp"
#include "procedures/trigger_sync/frame_matching.hpp"
#include "procedures/trigger_sync/trigger_sync_procedure.hpp"
#include "tests/support/aravis_gv_fake.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/schema.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;

namespace {
procedures::trigger_sync::TriggerSyncOptions software_trigger_options(std::size_t triggers, double rate_hz,
                                                                      Duration max_latency) {
  procedures::trigger_sync::TriggerSyncOptions o;
  o.triggers = triggers;
  o.rate_hz = rate_hz;
  o.match.max_latency = max_latency;
  return o;
}
}  // namespace

TEST_CASE("trigger sync against the Aravis fake GigE Vision camera: every frame is its own trigger's") {
  // The real GVCP/GVSP stack on loopback. The fake looks for a pending software trigger on a
  // grid of 1/trigger_frequency (200 Hz here), so most frames are filled within 5 ms of their
  // trigger; its single thread also serves the control channel and now and then fills one tens of
  // ms late. 4 triggers a second, 200 ms allowed for a frame to come.
  test::AravisGvFake fake("TIMERIG02");
  fake.set_trigger_frequency(200.0);
  // Ground truth from outside the matcher and the fit: the fake stamps a frame with the host's
  // CLOCK_REALTIME as it fills it, and the canonical clock is CLOCK_MONOTONIC.
  const std::int64_t realtime_minus_monotonic_ns = (g_get_real_time() - g_get_monotonic_time()) * 1000;
  const auto options = software_trigger_options(24, 4.0, milliseconds(200));
  procedures::trigger_sync::Acquisition acquisition;
  nlohmann::json rec;
  {
    Session session(SessionOptions{.bench_path = test::source_path("fixtures/benches/aravis-gv-fake.yaml"),
                                   .out_dir = test::scratch_dir("trigger-sync-gv").string()});
    const std::string started = session.runtime().wall_clock().utc_iso();
    procedures::trigger_sync::acquire(session, options, acquisition);
    rec = procedures::trigger_sync::analyse_trigger_sync(session, acquisition, options, started).to_json();
  }
  const auto& r = rec["results"];
  INFO(r.dump(1));
  CHECK(r["untriggered_frames"] == 0);  // it waits for its trigger
  CHECK(r["triggers"] == 24);
  // A frame can go missing: the fake's thread can miss a software trigger, and a loaded host can
  // lose a frame's packets on loopback. A missing frame is a drop; nothing else may be.
  const int frames = r["frames"].get<int>();
  CHECK(frames >= 20);
  CHECK(r["matched"] == frames);
  CHECK(r["dropped_frames"] == 24 - frames);
  CHECK(r["unmatched_frames"] == 0);
  // Each match against the truth: the frame was exposed after its trigger and before the next one
  // fired (the fake never exposes untriggered), so the matcher paired it with its cause.
  const auto matching = procedures::trigger_sync::match_frames(acquisition.triggers, acquisition.frames, options.match);
  REQUIRE(matching.matches.size() == static_cast<std::size_t>(frames));
  std::vector<double> delays_ms;
  for (const auto& m : matching.matches) {
    const auto& trigger = acquisition.triggers[m.trigger];
    const auto exposed =
        HostTime::from_ns(acquisition.frames[m.frame].exposure_start.ns() - realtime_minus_monotonic_ns);
    const double delay_ms = to_milliseconds(exposed - trigger.fired);
    INFO("trigger " << m.trigger << ": exposed " << delay_ms << " ms after it");
    CHECK(delay_ms > -to_milliseconds(trigger.uncertainty) - 0.01);
    if (m.trigger + 1 < acquisition.triggers.size()) {
      CHECK(exposed < acquisition.triggers[m.trigger + 1].fired);
    } else {
      CHECK(delay_ms < 250.0);  // one trigger period
    }
    delays_ms.push_back(delay_ms);
  }
  std::sort(delays_ms.begin(), delays_ms.end());
  INFO("median trigger -> exposure " << delays_ms[delays_ms.size() / 2] << " ms");
  CHECK(delays_ms[delays_ms.size() / 2] < 8.0);
  // The fitted offset is the clocks' offset plus the typical trigger -> fill delay.
  const auto& clock = r["camera_clock"];
  const double fitted_delay_ms =
      (clock["offset_us"]["value"].get<double>() * 1e3 - static_cast<double>(realtime_minus_monotonic_ns)) * 1e-6;
  CHECK(fitted_delay_ms > -1.0);
  CHECK(fitted_delay_ms < 30.0);
  CHECK(rec["outcome"] == "pass");
  CHECK(test::validate_record_json(rec, "trigger-sync-aravis-gv") == 0);
}

TEST_CASE("trigger sync against a camera that free-runs despite its trigger mode says so instead of matching") {
  // Aravis' in-process Fake camera accepts TriggerMode On / Software and keeps streaming at its
  // frame rate: the frames cannot be attributed to triggers.
  nlohmann::json rec;
  {
    Session session(SessionOptions{.bench_path = test::source_path("fixtures/benches/aravis-fake.yaml"),
                                   .out_dir = test::scratch_dir("trigger-sync-fake").string()});
    REQUIRE_FALSE(session.runtime().simulated());
    rec = procedures::trigger_sync::run(session, software_trigger_options(20, 20.0, milliseconds(45))).to_json();
  }
  const auto& r = rec["results"];
  INFO(r.dump(1));
  CHECK(r["untriggered_frames"].get<int>() >= 3);  // 25 frames/s for at least 250 ms
  CHECK(r["unmatched_frames"].get<int>() > 0);     // 25 frames/s against 20 triggers/s
  CHECK(rec["outcome"] == "fail");
  bool named = false;
  for (const auto& m : rec["measurements"]) {
    if (m["name"] == "untriggered_frames") {
      named = m["outcome"] == "fail";
    }
  }
  CHECK(named);
  CHECK_THAT(rec["notes"].dump(), Catch::Contains("not obeying its trigger mode"));
  CHECK(test::validate_record_json(rec, "trigger-sync-aravis-free-running") == 0);
}

TEST_CASE("trigger sync's Aravis camera: one that stops answering (control-lost) is a lost device") {
  Session session(SessionOptions{.bench_path = test::source_path("fixtures/benches/aravis-fake.yaml"),
                                 .out_dir = test::scratch_dir("trigger-sync-lost").string()});
  auto& camera = session.camera();  // set to its software trigger, as the bench says
  camera.start();
  // Before the loss the camera delivers (this fake free-runs, so a trigger is not what it waits for).
  std::size_t frames = 0;
  for (int attempt = 0; attempt < 5 && frames == 0; ++attempt) {
    camera.software_trigger();
    session.runtime().wait_for(milliseconds(200));
    frames += camera.take_frames().size();
  }
  REQUIRE(frames > 0);
  // What Aravis emits from its heartbeat when a GigE camera is unplugged or powered off.
  auto& aravis = dynamic_cast<drivers::camera::AravisCamera&>(camera);
  g_signal_emit_by_name(arv_camera_get_device(aravis.native()), "control-lost");
  const auto expect_lost = [](const auto& action) {
    try {
      action();
      FAIL("an Aravis call after control-lost must throw");
    } catch (const DeviceError& e) {
      CHECK(e.lost());
      CHECK_THAT(std::string(e.what()), Catch::Contains("Fake_1") && Catch::Contains("stopped answering"));
    }
  };
  expect_lost([&] { session.runtime().wait_for(milliseconds(50)); });  // the session pumps the camera
  expect_lost([&] { camera.software_trigger(); });
}
