#include <cmath>
#include <memory>

#include "procedures/clock_sync/steps.hpp"
#include "rig/host/rig_device.hpp"
#include "rig/sync/error_bound.hpp"

namespace timerig::procedures::clock_sync {

Acquisition acquire(Session& session, const SyncOptions& options, record::Record& rec) {
  Runtime& runtime = session.runtime();
  const auto clock_s = [&session] { return session.elapsed_s(); };
  Acquisition a;
  auto& seconds = a.seconds;
  auto& reset_times = a.reset_times;
  auto& convergence_changes = a.convergence_changes;
  auto& exchanges = a.exchanges;
  rig::host::RigDevice* rig = nullptr;
  std::optional<double> last_rtt_us;
  bool was_converged = false;
  rig::SyncErrorBound error_bound;
  // The session's rig outlives this run: its handlers below do nothing once the run is over.
  const auto alive = std::make_shared<bool>(true);

  const bool connected = rec.phase("connect", clock_s, [&] {
    rig = &session.rig();
    const auto& id = rig->client().identity();
    rec.provenance().rig_serial = id.serial;
    rec.provenance().rig_firmware = id.firmware;
    rec.provenance().rig_link = rig->link().provenance();
    rec.subject() = record::Subject{"rig", "timerig-rig", id.serial};
    error_bound.set_timer_hz(id.timer_hz);
    rig->sync().observe([&, run = std::weak_ptr<bool>(alive)](const rig::SyncExchange& x, bool accepted) {
      if (run.expired()) {
        return;
      }
      ++exchanges;
      error_bound.add(x);
      last_rtt_us = to_microseconds(x.rtt());
      const bool converged = rig->sync().estimate(x.t4).converged;
      if (converged != was_converged) {
        convergence_changes.emplace_back(x.t4.seconds(), converged);
        was_converged = converged;
      }
      if (options.on_exchange) {
        const auto& client = rig->client();
        options.on_exchange(
            ExchangeRow{x.t1.ns(), client.rig_to_ticks(x.t2), client.rig_to_ticks(x.t3), x.t4.ns(), accepted});
      }
    });
    rig->client().on_reset([&, run = std::weak_ptr<bool>(alive)](const rig::host::RigIdentity&) {
      if (run.expired()) {
        return;
      }
      error_bound.clear();
      reset_times.push_back(runtime.now().seconds());
      if (was_converged) {
        convergence_changes.emplace_back(runtime.now().seconds(), false);
        was_converged = false;
      }
    });
  });

  a.start_s = runtime.now().seconds();
  if (connected) {
    rec.phase("synchronise", clock_s, [&] {
      rig->sync().set_acquisition_rate(options.acquisition_rate_hz);
      rig->sync().start(options.rate_hz, options.burst);
      const HostTime start = runtime.now();
      auto* truth = rig->ground_truth();
      // Whole seconds, tolerant of a duration parsed a hair above its nominal value.
      const auto total = static_cast<std::int64_t>(std::ceil(to_seconds(options.duration) - 1e-6));
      for (std::int64_t k = 1; k <= total && !runtime.stop_requested(); ++k) {
        runtime.wait_until(start + timerig::seconds(k));
        rig->ensure_connected();
        const HostTime now = runtime.now();
        const rig::SyncEstimate e = rig->sync().estimate(now);
        SyncSecond s;
        s.t_host_s = now.seconds();
        s.empty = e.empty;
        s.offset_us = e.empty ? 0.0 : to_microseconds(e.model.offset_at(now));
        s.drift_ppm = e.model.rate_ppm();
        s.drift_sigma_ppm = e.model.rate_sigma() * 1e6;
        s.uncertainty_us = to_microseconds(e.uncertainty);
        if (const auto bound = error_bound.at(e, now)) {
          s.error_bound_us = to_microseconds(*bound);
        }
        s.converged = e.converged;
        s.samples_used = e.samples_used;
        s.rtt_us = last_rtt_us;
        last_rtt_us.reset();
        // While the simulated rig is off (before boot, during a reset) it has no clock to be true to.
        if (truth != nullptr && truth->running()) {
          s.truth_offset_us = truth->offset_ns(now) / 1000.0;
          s.truth_drift_ppm = truth->rate_ppm(now);
        }
        seconds.push_back(s);
        if (options.on_second) {
          options.on_second(s);
        }
      }
      rig->sync().stop();
    });
  }

  if (rig != nullptr) {
    rig->sync().stop();  // its observers hold this run's locals; the session keeps the rig
    a.accepted = rig->sync().accepted();
    a.rejected = rig->sync().rejected();
    a.resets = rig->sync().resets();
    a.rig_serial = rig->client().identity().serial;
    a.simulated = rig->ground_truth() != nullptr;
  }
  return a;
}

}  // namespace timerig::procedures::clock_sync
