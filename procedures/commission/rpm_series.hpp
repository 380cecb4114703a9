#pragma once
// From what the host receives to what the step fit reads.
//
// ESC telemetry is sample-and-hold: the ESC measures, then repeats that value for several messages,
// each leaving a fixed delay after its sample. Only the first message of each run of equal values
// is new information, and the start of its transfer on the bus is the sample instant plus that
// constant delay (which the fit's dead time absorbs, and the tachometer or a declared delay
// separates). The tachometer's edges give, per
// revolution, the mean speed over that revolution: an interval observation, not a point.

#include <vector>

#include "core/time/timestamp.hpp"
#include "drivers/edges/edge.hpp"
#include "procedures/commission/fopdt_fit.hpp"

namespace timerig::procedures::commission {

struct RpmPoint {
  HostTime t;
  double rpm = 0;
};

struct RpmInterval {
  HostTime a;
  HostTime b;
  double rpm = 0;  ///< mean over [a, b]
};

/// Keeps the first message of each run of repeated values.
std::vector<RpmPoint> first_of_each_hold(const std::vector<RpmPoint>& telemetry);

/// Mean speed of each whole revolution (`blades` consecutive edge intervals), each starting at the
/// edge after the previous one's last: revolutions that shared an edge would share its timing
/// error (one longer, the next shorter), which a fit treating them as independent would read as
/// more precision than there is. The count restarts after a gap longer than `max_gap` (the motor stopped) and after
/// a gap in the edges' sequence numbers (an edge lost on the way): a revolution counted across a
/// lost edge would span more than one turn. Edges are taken in sequence order.
std::vector<RpmInterval> revolutions_from_edges(std::vector<drivers::HostEdge> edges, int blades, Duration max_gap);
/// The same for stamps known to be complete and in order.
std::vector<RpmInterval> revolutions_from_edges(const std::vector<HostTime>& edges, int blades, Duration max_gap);

/// One step's observations, times relative to `command` (seconds), from `window_start` to `window_end`.
StepData cut_step(const std::vector<RpmPoint>& points, HostTime command, HostTime window_start, HostTime window_end,
                  bool up);
StepData cut_step(const std::vector<RpmInterval>& intervals, HostTime command, HostTime window_start,
                  HostTime window_end, bool up);

}  // namespace timerig::procedures::commission
