#pragma once
// Any edge source seen on the canonical clock: each edge's canonical stamp becomes its stamp, so a
// consumer that works in host time (a tachometer's revolution timing, a monitor) takes the rig's
// hardware-stamped edges exactly like a host's own. Edges the observer could not place on the
// canonical clock (no clock model yet, stamped before a reset) are not handed out; they are
// counted with the lost ones.

#include <memory>
#include <utility>
#include <vector>

#include "drivers/edges/edge.hpp"

namespace timerig::drivers {

template <class SourceDomain>
class CanonicalEdgeSource final : public HostEdgeSource {
 public:
  explicit CanonicalEdgeSource(std::unique_ptr<EdgeSource<SourceDomain>> source) : source_(std::move(source)) {}

  [[nodiscard]] std::string name() const override { return source_->name(); }
  std::vector<HostEdge> take_edges() override {
    std::vector<HostEdge> out;
    for (auto& e : source_->take_edges()) {
      if (!e.canonical_valid) {
        ++unplaced_;
        continue;
      }
      out.push_back(
          HostEdge{e.canonical, e.canonical, true, e.uncertainty, e.polarity, e.sequence, std::move(e.source_name)});
    }
    return out;
  }
  [[nodiscard]] std::uint64_t lost_edges() const override { return source_->lost_edges() + unplaced_; }
  [[nodiscard]] EdgeLosses losses() const override {
    EdgeLosses l = source_->losses();
    if (l.count) {
      *l.count += unplaced_;
    }
    return l;
  }

 private:
  std::unique_ptr<EdgeSource<SourceDomain>> source_;
  std::uint64_t unplaced_ = 0;
};

}  // namespace timerig::drivers
