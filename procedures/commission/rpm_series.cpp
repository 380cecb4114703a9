#include "procedures/commission/rpm_series.hpp"

#include <algorithm>

namespace timerig::procedures::commission {

std::vector<RpmPoint> first_of_each_hold(const std::vector<RpmPoint>& telemetry) {
  std::vector<RpmPoint> out;
  for (std::size_t i = 0; i < telemetry.size(); ++i) {
    if (i == 0 || telemetry[i].rpm != telemetry[i - 1].rpm) {
      out.push_back(telemetry[i]);
    }
  }
  return out;
}

std::vector<RpmInterval> revolutions_from_edges(std::vector<drivers::HostEdge> edges, int blades, Duration max_gap) {
  std::vector<RpmInterval> out;
  if (blades < 1) {
    return out;
  }
  // A link may deliver edge reports out of order; the capture's numbering is the true order.
  std::stable_sort(edges.begin(), edges.end(), [](const auto& x, const auto& y) { return x.sequence < y.sequence; });
  std::size_t start = 0;
  bool skip = false;
  for (std::size_t i = 1; i < edges.size(); ++i) {
    const HostTime t = edges[i].canonical;
    const HostTime prev = edges[i - 1].canonical;
    if (skip || t - prev > max_gap || t <= prev || edges[i].sequence != edges[i - 1].sequence + 1) {
      start = i;  // the count restarts after a gap
      skip = false;
      continue;
    }
    if (i - start == static_cast<std::size_t>(blades)) {
      const double dt = to_seconds(t - edges[start].canonical);
      out.push_back({edges[start].canonical, t, 60.0 / dt});
      skip = true;  // the next revolution starts at the next edge: no edge shared, no error shared
    }
  }
  return out;
}

std::vector<RpmInterval> revolutions_from_edges(const std::vector<HostTime>& edges, int blades, Duration max_gap) {
  std::vector<drivers::HostEdge> numbered(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i) {
    numbered[i].canonical = edges[i];
    numbered[i].sequence = i;
  }
  return revolutions_from_edges(std::move(numbered), blades, max_gap);
}

StepData cut_step(const std::vector<RpmPoint>& points, HostTime command, HostTime window_start, HostTime window_end,
                  bool up) {
  StepData st{up, {}};
  for (const auto& p : points) {
    if (p.t >= window_start && p.t < window_end) {
      const double t = to_seconds(p.t - command);
      st.samples.push_back({t, t, p.rpm});
    }
  }
  return st;
}

StepData cut_step(const std::vector<RpmInterval>& intervals, HostTime command, HostTime window_start,
                  HostTime window_end, bool up) {
  StepData st{up, {}};
  for (const auto& iv : intervals) {
    if (iv.a >= window_start && iv.b < window_end) {
      st.samples.push_back({to_seconds(iv.a - command), to_seconds(iv.b - command), iv.rpm});
    }
  }
  return st;
}

}  // namespace timerig::procedures::commission
