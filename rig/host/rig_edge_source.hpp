#pragma once
// One capture input of the rig as an edge source (drivers::RigEdgeSource): the edges its timer
// stamped (a GPS PPS, a tachometer photodiode, a camera strobe), each also placed on the canonical
// clock through the rig's clock-sync estimate, with that estimate's uncertainty.
//
// The rig stamps in hardware, so the rig stamp is exact to a timer tick; the canonical stamp is
// only as good as the sync. An edge is converted when it is taken, with the newest estimate
// evaluated at the edge (it has seen the exchanges around it). An edge stamped before a rig reset
// keeps its rig stamp but gets no canonical one: its counter no longer exists.
//
// Edges lost on the rig (a full edge log) and edge events lost on the link are counted from the
// rig's cumulative drop count and its edge sequence numbers; both are counted across all inputs,
// since neither says which input lost the edge. Each edge's `sequence` follows the rig's numbering,
// so a consumer that needs consecutive edges (a tachometer's revolutions) sees where one is missing;
// edges of other inputs leave gaps too, which only costs such a consumer a restart.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/edges/edge.hpp"
#include "rig/host/rig_device.hpp"

namespace timerig::rig::host {

class RigCapturedEdgeSource final : public drivers::RigEdgeSource {
 public:
  /// Enables capture of `edges` (protocol::Edge bitmask) on input `channel` and waits for the
  /// rig's ack. Throws BadInput for a channel the rig does not have, DeviceError when it does
  /// not answer. The rig must outlive the source.
  RigCapturedEdgeSource(RigDevice& rig, std::uint8_t channel,
                        std::uint8_t edges = static_cast<std::uint8_t>(protocol::Edge::rising), std::string name = {});

  [[nodiscard]] std::string name() const override { return name_; }
  std::vector<drivers::RigEdge> take_edges() override;
  [[nodiscard]] std::uint64_t lost_edges() const override { return lost_ + link_lost_; }
  /// Edges handed out without a canonical stamp (no estimate yet, or stamped before a reset).
  [[nodiscard]] std::uint64_t unconverted_edges() const { return unconverted_; }

 private:
  /// The edge's sequence number: the rig's (unwrapped), so that gaps show lost edges.
  std::uint64_t number(const RigEdge& e);

  RigDevice& rig_;
  std::uint8_t channel_;
  std::string name_;
  Duration tick_sigma_;  // the timer's quantization, one sigma
  std::uint64_t sequence_ = 0;
  std::uint64_t lost_ = 0;       // the rig's edge log overflowed
  std::uint64_t link_lost_ = 0;  // edge events lost on the link
  std::uint64_t missed_at_open_ = 0;
  std::uint64_t unconverted_ = 0;
  std::optional<std::uint16_t> last_seq_;
  std::optional<std::uint32_t> last_dropped_;
  std::uint64_t last_resets_ = 0;
};

}  // namespace timerig::rig::host
