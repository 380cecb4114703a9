#pragma once
// An edge on a timing line (a GPS PPS, a camera strobe), as one observer saw it: the stamp in the
// observer's own clock, the same instant in canonical time when the observer can convert it, and
// how far either can be trusted. A PPS edge seen both by the host and by the rig is the same
// physical instant in two clocks: the ground truth of the rig <-> host offset.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/time/timestamp.hpp"

namespace timerig::drivers {

enum class Polarity { rising, falling };

inline const char* to_string(Polarity p) { return p == Polarity::rising ? "rising" : "falling"; }

template <class SourceDomain>
struct Edge {
  Timestamp<SourceDomain> source{};  ///< stamp in the observer's own clock
  HostTime canonical{};              ///< canonical stamp (equal to `source` for host observers)
  bool canonical_valid = false;      ///< false when the observer has no clock model yet
  Duration uncertainty{0};           ///< one sigma of the stamp
  Polarity polarity = Polarity::rising;
  std::uint64_t sequence = 0;  ///< the observer's own edge counter (gaps mean lost edges)
  std::string source_name;     ///< which observer ("pps0", "gpiochip0:17", "rig.in0")
};

using HostEdge = Edge<domain::Host>;
using RigEdge = Edge<domain::Rig>;

/// What an observer knows of the edges it lost. `count` is null when its interface cannot see
/// its own losses, and `unknown_because` then says why. `train_gaps` counts edges missing from a
/// train of known period (a PPS): lost by the observer or never sent, which it cannot tell apart.
struct EdgeLosses {
  std::optional<std::uint64_t> count;
  std::string unknown_because;
  std::uint64_t train_gaps = 0;
};

/// Something that stamps edges of one line. Backends: RFC 2783 /dev/ppsN, libgpiod line events,
/// the rig's input capture, and the simulated observers of mock lines.
template <class SourceDomain>
class EdgeSource {
 public:
  virtual ~EdgeSource() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// Edges stamped since the last call, in stamp order.
  virtual std::vector<Edge<SourceDomain>> take_edges() = 0;
  /// Edges the backend knows it lost (sequence gaps, overflowed queues) since it was opened.
  [[nodiscard]] virtual std::uint64_t lost_edges() const = 0;
  /// The same, or unknown with the reason on an interface that cannot see its losses.
  [[nodiscard]] virtual EdgeLosses losses() const { return EdgeLosses{lost_edges(), {}, 0}; }
};

using HostEdgeSource = EdgeSource<domain::Host>;
using RigEdgeSource = EdgeSource<domain::Rig>;

}  // namespace timerig::drivers
