#include <algorithm>
#include <memory>

#include "core/errors.hpp"
#include "procedures/pps/steps.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sync/error_bound.hpp"
#include "rig/sync/sync_schedule.hpp"

namespace timerig::procedures::pps {

namespace {
constexpr Duration kStep = milliseconds(500);
}  // namespace

/// Acquires the PPS for the run's duration from the host's observer and, when the PPS wire also
/// goes to a rig input (`pps.rig_channel`) and the bench has a rig, from the rig's input capture
/// through the rig's own host driver (sim, hid, usb, serial, qemu alike): the rig's timer stamps
/// the pulses, and its clock sync runs the chosen estimator over the rig's link, so that link's
/// asymmetry is what the truth check finds.
void acquire(Session& session, const PpsOptions& options, Acquired& a) {
  auto& runtime = session.runtime();
  const auto& bench = session.bench();
  drivers::EdgeInput& host = session.pps();
  const int rig_channel = session.pps_rig_channel();
  a.host_name = host.edges->name();
  a.reports_quantization = host.receiver != nullptr && host.receiver->reports_quantization();

  rig::host::RigDevice* rig = nullptr;
  std::unique_ptr<drivers::RigEdgeSource> capture;
  rig::SyncErrorBound error_bound;
  // The session's rig outlives this run: its handlers below do nothing once the run is over.
  const auto alive = std::make_shared<bool>(true);
  if (rig_channel >= 0 && bench.has("rig")) {
    rig = &session.rig();
    error_bound.set_timer_hz(rig->client().identity().timer_hz);
    rig->sync().observe([&error_bound, run = std::weak_ptr<bool>(alive)](const rig::SyncExchange& x, bool /*used*/) {
      if (!run.expired()) {
        error_bound.add(x);
      }
    });
    rig->client().on_reset([&error_bound, run = std::weak_ptr<bool>(alive)](const rig::host::RigIdentity&) {
      if (!run.expired()) {
        error_bound.clear();
      }
    });
    rig->sync().start(rig::kDefaultSyncSchedule);
    capture = session.rig_capture(rig_channel);
    a.rig_name = capture->name();
    a.rig_serial = rig->client().identity().serial;
    a.rig_firmware = rig->client().identity().firmware;
    a.rig_link = rig->link().provenance();
    a.has_rig = true;
  }

  const HostTime end = runtime.now() + options.duration;
  // The counts and the final model are kept however the acquisition ends: a device lost mid-run
  // leaves its edges so far for the analysis, and the record says it is partial.
  const auto finish = [&] {
    a.host_lost = host.edges->losses();
    if (rig) {
      rig->sync().stop();
      a.exchanges = rig->sync().accepted() + rig->sync().rejected();
      a.exchanges_rejected = rig->sync().rejected();
      a.rig_lost = capture->losses();
      if (const auto est = rig->sync().estimate(runtime.now()); est.converged) {
        a.final_model = est.model;
      }
    }
  };
  try {
    while (runtime.now() < end && !runtime.stop_requested()) {
      runtime.wait_until(std::min(end, runtime.now() + kStep));
      if (rig) {
        for (auto& e : capture->take_edges()) {
          a.rig_edges.push_back(e);
        }
      }
      if (host.receiver != nullptr) {
        for (auto& r : host.receiver->take_quantization_reports()) {
          a.reports.push_back(r);
        }
      }
      for (auto& e : host.edges->take_edges()) {
        if (rig && e.polarity == drivers::Polarity::rising) {
          const auto est = rig->sync().estimate(e.canonical);
          if (est.converged) {
            a.estimates.push_back({e.canonical, est.model, est.uncertainty, error_bound.at(est, e.canonical)});
          }
        }
        a.host_edges.push_back(e);
      }
      if (rig) {
        rig->ensure_connected();  // after taking what arrived before it went
      }
    }
  } catch (const DeviceError&) {
    finish();
    throw;
  }
  finish();
}

}  // namespace timerig::procedures::pps
