#pragma once
// The host's side of the rig protocol, over any Link: hello/identify, timesync exchanges,
// scheduled pulses and their fired reports, input configuration and edge events, status, and
// reset detection (the boot counter changes; the client re-applies the input configuration and
// tells its listeners so that clock sync starts over).
//
// Links lose frames. Every command (schedule pulse, configure input, set counter) is sent again,
// unchanged and with its sequence number, until the rig answers it or its deadline passes; the rig
// answers a repeat without running it twice. The wait between sends follows the link: twice the
// longest of the last 16 round trips, between 20 and 200 ms.
//
// Nothing here sleeps or reads a clock on its own: waiting goes through the Runtime (events of the
// simulated world, or pumps of the real link), stamps come from the clock the runtime owns.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/runtime/runtime.hpp"
#include "rig/host/link.hpp"
#include "rig/protocol/frame.hpp"
#include "rig/sync/clock_sync_estimator.hpp"

namespace timerig::rig::host {

struct RigIdentity {
  std::string serial;
  std::string firmware;  ///< "major.minor.patch"
  /// What the rig's timer counts: "crystal"; "internal_rc" or "internal_rc_no_pll" when the board's
  /// crystal did not start (a clock good to about 1 %); "emulated" for QEMU and the sim rig.
  protocol::ClockSource clock_source = protocol::ClockSource::crystal;
  std::uint32_t timer_hz = 0;
  std::uint8_t counter_bits = 0;
  std::uint32_t boot_counter = 0;
  std::uint8_t output_channels = 0;
  std::uint8_t input_channels = 0;
  std::uint16_t edge_log_capacity = 0;
};

struct RigEdge {
  std::uint8_t channel = 0;
  protocol::Edge edge = protocol::Edge::rising;
  RigTime stamp;
  std::uint32_t dropped = 0;  ///< cumulative edges lost in the rig's log
  std::uint16_t seq = 0;      ///< the rig's edge counter (all channels), wraps
  HostTime arrival;
  /// Resets the client had seen when the edge arrived: an edge from before a reset is stamped on
  /// a counter that no longer exists, so no current clock estimate can place it.
  std::uint64_t resets_seen = 0;
};

struct RigPulseReport {
  std::uint32_t pulse_id = 0;
  std::uint8_t channel = 0;
  RigTime fired;
  Duration width{0};
  bool late = false;
  bool cancelled = false;
  HostTime arrival;
};

struct RigClientStats {
  std::uint64_t frames_received = 0;
  std::uint64_t frames_rejected = 0;    ///< failed COBS/CRC/length on the host side
  std::uint64_t rig_frames_missed = 0;  ///< gaps in the rig's sequence numbers
  std::uint64_t errors_from_rig = 0;
  std::uint64_t resets_seen = 0;
  std::uint64_t exchanges = 0;
  std::uint64_t edge_events_missed = 0;  ///< gaps in the rig's edge numbering (events lost on the link)
  std::uint64_t commands_resent = 0;     ///< command frames sent again for want of an answer
  std::uint64_t commands_expired = 0;    ///< commands never answered before their deadline
};

class RigClient {
 public:
  using ExchangeHandler = std::function<void(const SyncExchange&)>;
  using ResetHandler = std::function<void(const RigIdentity&)>;

  /// The link and runtime must outlive the client.
  RigClient(Link& link, Runtime& runtime);
  ~RigClient();
  RigClient(const RigClient&) = delete;
  RigClient& operator=(const RigClient&) = delete;

  /// Sends hello and waits for identify. Throws DeviceError when the rig does not answer.
  const RigIdentity& hello(Duration timeout = milliseconds(500), int attempts = 3);
  [[nodiscard]] const RigIdentity& identity() const { return identity_; }
  [[nodiscard]] bool identified() const { return identified_; }

  /// Starts one timesync exchange; its result goes to the exchange handler when the reply comes.
  void send_timesync();
  /// One exchange, waiting for its reply; nothing on timeout (loss) or when the rig reset meanwhile.
  std::optional<SyncExchange> timesync(Duration timeout = milliseconds(200));
  void on_exchange(ExchangeHandler handler) { exchange_handlers_.push_back(std::move(handler)); }
  void on_reset(ResetHandler handler) { reset_handlers_.push_back(std::move(handler)); }

  /// Requests a pulse at rig time `at` (asynchronous: acks, errors and the fired report follow).
  /// The request is sent again until acknowledged, up to `deadline` (default: half a second).
  std::uint32_t schedule_pulse(std::uint8_t channel, RigTime at, Duration width,
                               protocol::Polarity polarity = protocol::Polarity::active_high,
                               std::optional<HostTime> deadline = std::nullopt);
  /// Enables capture of `edges` (protocol::Edge bitmask) on an input. Waits for the ack, sending
  /// again meanwhile; throws DeviceError when none came within `timeout`.
  void configure_input(std::uint8_t channel, std::uint8_t edges, Duration timeout = milliseconds(500));
  /// Asks for the rig's status (again while no answer comes); nothing on timeout.
  std::optional<protocol::Status> status(Duration timeout = milliseconds(500));
  /// The set-counter test hook: loads the rig's extended counter. Waits for the ack, as configure_input.
  void set_counter(std::uint64_t ticks, Duration timeout = milliseconds(500));

  /// Commands sent and not yet answered.
  [[nodiscard]] std::size_t commands_pending() const { return pending_.size(); }
  /// The wait before a command is sent again.
  [[nodiscard]] Duration retry_interval() const;

  std::vector<RigPulseReport> take_pulses();
  std::vector<RigEdge> take_edges();
  /// Errors the rig reported (oldest first), emptied by the call.
  std::vector<protocol::Error> take_errors();

  [[nodiscard]] RigTime ticks_to_rig(std::uint64_t ticks) const;
  [[nodiscard]] std::uint64_t rig_to_ticks(RigTime t) const;
  [[nodiscard]] Duration ticks_to_duration(std::uint64_t ticks) const;
  [[nodiscard]] const RigClientStats& stats() const { return stats_; }
  [[nodiscard]] Link& link() { return link_; }
  [[nodiscard]] Runtime& runtime() { return runtime_; }

 private:
  /// A command on its way: resent unchanged (same sequence number) until answered or expired.
  struct PendingCommand {
    std::vector<std::uint8_t> wire;
    protocol::MsgType type;
    HostTime first_sent;
    HostTime next_send;
    HostTime deadline;
    int sends = 1;
  };

  void receive(HostTime arrival, std::span<const std::uint8_t> bytes);
  void handle(const protocol::Frame& frame, HostTime arrival);
  void note_boot_counter(std::uint32_t boot_counter);
  std::uint16_t next_seq();
  template <class Msg>
  std::uint16_t send(const Msg& msg);
  template <class Msg>
  std::uint16_t send_command(const Msg& msg, HostTime deadline);
  /// The command `seq` was answered (ack or error).
  void answered(std::uint16_t seq, HostTime arrival);
  /// Sends again what is due, gives up on what has expired.
  void resend_due();
  void check_retries_at(HostTime when);
  void note_round_trip(Duration rtt);
  /// Waits for the answer to command `seq`; throws DeviceError naming `what` when none came.
  void await_answer(std::uint16_t seq, const std::string& what);
  /// Lets time pass until `done` or the timeout; returns done().
  bool wait(const std::function<bool()>& done, Duration timeout);

  Link& link_;
  Runtime& runtime_;
  protocol::FrameDecoder decoder_;
  RigIdentity identity_;
  bool identified_ = false;
  std::uint16_t tx_seq_ = 0;
  std::optional<std::uint16_t> last_rx_seq_;
  std::optional<std::uint16_t> last_edge_seq_;
  std::uint32_t hello_nonce_ = 0;
  std::uint32_t next_pulse_id_ = 1;
  std::map<std::uint8_t, std::uint8_t> configured_inputs_;
  std::map<std::uint16_t, PendingCommand> pending_;
  std::map<std::uint16_t, int> expired_;  // awaited commands that got no answer -> sends made
  std::set<std::uint16_t> awaited_;
  std::deque<std::uint16_t> answered_;  // commands answered lately, whose repeats may still be answered
  std::deque<Duration> round_trips_;
  HostTime hello_sent_;
  std::optional<protocol::Status> last_status_;
  std::uint64_t status_replies_ = 0;
  std::optional<SyncExchange> last_exchange_;
  std::deque<RigPulseReport> pulses_;
  std::deque<RigEdge> edges_;
  std::deque<protocol::Error> errors_;
  std::vector<ExchangeHandler> exchange_handlers_;
  std::vector<ResetHandler> reset_handlers_;
  RigClientStats stats_;
  // Shared with scheduled retry checks, which may outlive this object.
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
  RealRuntime::PumpRegistration pump_;  // retries on a real runtime
};

}  // namespace timerig::rig::host
