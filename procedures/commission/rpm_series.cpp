#include "procedures/commission/rpm_series.hpp"

namespace timerig::commission {

std::vector<RpmPoint> first_of_each_hold(const std::vector<RpmPoint>& telemetry) {
  std::vector<RpmPoint> out;
  for (std::size_t i = 0; i < telemetry.size(); ++i) {
    if (i == 0 || telemetry[i].rpm != telemetry[i - 1].rpm) {
      out.push_back(telemetry[i]);
    }
  }
  return out;
}

std::vector<RpmInterval> revolutions_from_edges(const std::vector<HostTime>& edges, int blades, Duration max_gap) {
  std::vector<RpmInterval> out;
  if (blades < 1) {
    return out;
  }
  std::size_t start = 0;
  for (std::size_t i = 1; i < edges.size(); ++i) {
    if (edges[i] - edges[i - 1] > max_gap || edges[i] <= edges[i - 1]) {
      start = i;  // the count restarts after a gap
      continue;
    }
    if (i - start == static_cast<std::size_t>(blades)) {
      const double dt = to_seconds(edges[i] - edges[start]);
      out.push_back({edges[start], edges[i], 60.0 / dt});
      start = i;
    }
  }
  return out;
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

}  // namespace timerig::commission
