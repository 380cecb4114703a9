#include "procedures/trigger_sync/steps.hpp"

namespace timerig::procedures::trigger_sync {

Analysis analyse(record::Record& rec, Session& session, const Acquisition& a, const TriggerSyncOptions& options,
                 bool acquired) {
  auto clock_s = [&session] { return session.elapsed_s(); };
  Analysis out;
  auto& m = out.matching;
  auto& fit = out.fit;
  auto& delays_ns = out.delays_ns;
  auto& fitted = out.fitted;
  rec.phase("match", clock_s, [&] { m = match_frames(a.triggers, a.frames, options.match); });
  out.has_latch = !a.frames.empty() && a.frames.front().trigger_latch.has_value();
  const bool has_latch = out.has_latch;
  rec.phase("fit", clock_s, [&] {
    std::vector<StampPair> pairs;
    for (const auto& mm : m.matches) {
      const auto& f = a.frames[mm.frame];
      const auto& t = a.triggers[mm.trigger];
      if (!t.reported) {
        continue;
      }
      // With a latch, the pair is one instant (the trigger edge) in two clocks. Without it, the
      // exposure start is used, and the trigger delay is folded into the fitted offset.
      pairs.push_back({t.fired, has_latch ? *f.trigger_latch : f.exposure_start, t.uncertainty});
      fitted.push_back(mm.trigger);
    }
    if (pairs.size() < 3 && !acquired) {
      return;  // the acquisition ended early, before three triggers were matched: nothing to fit
    }
    fit = fit_camera_clock(pairs);
    if (has_latch) {
      for (const auto& mm : m.matches) {
        const auto& f = a.frames[mm.frame];
        // Camera-clock interval to canonical duration through the fitted rate.
        delays_ns.push_back(static_cast<double>((f.exposure_start - *f.trigger_latch).count()) /
                            (1.0 + fit->drift_ppm * 1e-6));
      }
    }
  });

  return out;
}

}  // namespace timerig::procedures::trigger_sync
