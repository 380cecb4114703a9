#pragma once
// libgpiod v1 line events as edges. The kernel stamps each edge in its interrupt handler (on
// CLOCK_MONOTONIC since Linux 5.7, CLOCK_REALTIME before: `realtime_minus_monotonic` moves old
// kernels' stamps into canonical time). Both edges or one polarity can be requested.
//
// Debounce policy ("lockout"): the first edge after a quiet line is taken at its kernel stamp, and
// every edge within `debounce` after it is counted as a bounce and dropped, so a noisy contact
// yields one edge per transition, stamped at its first crossing.
//
// Losses: the v1 uAPI queues a line's events in a kernel FIFO of 16 and drops new ones while it is
// full, with no sequence number or counter to show it. lost_edges() is therefore unknown here
// (losses() says so and why); what can be seen is a train of known period (`expected_period`, a
// PPS's 1 s) coming back with a gap.

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "drivers/edges/edge.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace timerig::drivers {

enum class EdgeRequest { rising, falling, both };

struct GpiodEdgeOptions {
  std::string chip;  ///< "/dev/gpiochip0" or "gpiochip0"
  unsigned offset = 0;
  EdgeRequest edges = EdgeRequest::both;
  Duration debounce{0};
  Duration realtime_minus_monotonic{0};  ///< non-zero only for kernels that stamp on CLOCK_REALTIME
  Duration stamp_sigma = microseconds(2);
  std::string consumer = "timerig";
  /// The line's period when it carries a periodic train (a PPS: 1 s): gaps in it are counted.
  std::optional<Duration> expected_period;
};

class GpiodEdgeSource final : public HostEdgeSource {
 public:
  explicit GpiodEdgeSource(GpiodEdgeOptions options);
  ~GpiodEdgeSource() override;
  GpiodEdgeSource(const GpiodEdgeSource&) = delete;
  GpiodEdgeSource& operator=(const GpiodEdgeSource&) = delete;

  [[nodiscard]] std::string name() const override { return name_; }
  /// Waits at most `timeout` for events and reads every one that is ready.
  void poll(Duration timeout);
  std::vector<HostEdge> take_edges() override { return std::exchange(pending_, {}); }
  /// No loss this API can see: the count that matters is losses(), which says it is unknown.
  [[nodiscard]] std::uint64_t lost_edges() const override { return 0; }
  [[nodiscard]] EdgeLosses losses() const override;
  /// Edges dropped by the debounce policy.
  [[nodiscard]] std::uint64_t bounces() const { return bounces_; }

 private:
  void accept(HostTime stamp, Polarity polarity);
  void count_train_gap(HostTime stamp, Polarity polarity);
  GpiodEdgeOptions options_;
  std::string name_;
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
  std::optional<HostTime> last_accepted_;
  std::optional<HostTime> last_of_polarity_[2];  // rising, falling: for the train's period
  std::uint64_t train_gaps_ = 0;
  std::uint64_t sequence_ = 0;
  std::uint64_t bounces_ = 0;
  std::vector<HostEdge> pending_;
};

}  // namespace timerig::drivers
