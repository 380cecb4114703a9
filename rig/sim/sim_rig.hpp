#pragma once
// The rig on the host: the portable firmware core over a HAL whose timer is an Oscillator of the
// simulated world, whose outputs drive the world's "rig.out<N>" wires and whose inputs stamp the
// edges of "rig.in<N>", behind a simulated link with latency, queueing jitter, RTT spikes,
// asymmetry, loss and corruption, and optionally a USB-UART bridge's latency timer. Boots at `boot_at_s`, resets
// (counter back to 0, boot counter up) at each `reset_at_s`.
//
// The host reaches it only through the Link that make_link() returns, exactly as it would reach
// the board. The mock_* accessors expose ground truth for tests and for `truth_offset_us`; no
// estimator may call them.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/sim/oscillator.hpp"
#include "core/sim/sim_world.hpp"
#include "core/time/clock.hpp"
#include "rig/firmware/core/firmware_core.hpp"
#include "rig/firmware/core/hal.hpp"
#include "rig/host/link.hpp"
#include "rig/host/rig_ground_truth.hpp"
#include "rig/sim/sim_rig_config.hpp"

namespace timerig::rig::sim_port {

inline constexpr firmware::FirmwareVersion kSimFirmwareVersion{0, 1, 0};

class SimLink;

class SimRig final : public firmware::Hal, public host::RigGroundTruth {
 public:
  static constexpr std::uint8_t kOutputs = 4;
  static constexpr std::uint8_t kInputs = 16;
  /// The timer's rate unless the bench sets `timer_hz` (the board's TIM2 runs at 1 MHz).
  static constexpr std::uint32_t kDefaultTimerHz = 1000000;
  /// Time the firmware takes from a frame's arrival to handling it (T2 is stamped at arrival).
  static constexpr Duration kTurnaround = microseconds(30);
  /// Time a reset keeps the rig silent.
  static constexpr Duration kResetDowntime = milliseconds(50);

  SimRig(sim::SimWorld& world, SimRigParams params);
  ~SimRig();
  SimRig(const SimRig&) = delete;
  SimRig& operator=(const SimRig&) = delete;

  /// The host's end of the simulated link (one at a time).
  std::unique_ptr<host::Link> make_link();

  // --- ground truth: mocks and tests only ----------------------------------------------------
  /// Rig time - canonical host time at host time t, as the rig's extended counter would show it
  /// (unquantised); includes offset, drift, random walk, resets and counter loads. Only meaningful
  /// while mock_running(): a rig that is off has no clock.
  [[nodiscard]] double mock_truth_offset_ns(HostTime t);
  /// Fractional frequency error of the rig's oscillator at t, in ppm.
  [[nodiscard]] double mock_truth_rate_ppm(HostTime t);
  [[nodiscard]] std::uint32_t mock_boots() const { return boots_; }
  [[nodiscard]] bool mock_running() const { return core_.has_value(); }
  // RigGroundTruth: what the host's rig device hands tests and truth columns.
  [[nodiscard]] bool running() const override { return mock_running(); }
  [[nodiscard]] double offset_ns(HostTime t) override { return mock_truth_offset_ns(t); }
  [[nodiscard]] double rate_ppm(HostTime t) override { return mock_truth_rate_ppm(t); }
  [[nodiscard]] const SimRigParams& params() const { return params_; }

  // --- Hal ------------------------------------------------------------------------------------
  std::uint32_t counter() override;
  void set_counter(std::uint32_t value) override;
  [[nodiscard]] std::uint32_t timer_hz() const override { return params_.timer_hz; }
  [[nodiscard]] std::uint8_t counter_bits() const override { return 32; }
  [[nodiscard]] std::uint8_t output_channels() const override { return kOutputs; }
  bool arm_pulse(std::uint8_t channel, std::uint32_t at_counter, std::uint32_t width_ticks, bool active_low) override;
  void disarm_pulse(std::uint8_t channel) override;
  [[nodiscard]] std::uint32_t min_lead_ticks() const override { return 10; }
  [[nodiscard]] std::uint8_t input_channels() const override { return kInputs; }
  void configure_capture(std::uint8_t channel, std::uint8_t edges) override;
  void link_write(const std::uint8_t* data, std::size_t length) override;
  [[nodiscard]] std::uint32_t boot_counter() const override { return boots_; }
  void serial(char out[firmware::kSerialLength]) const override;
  [[nodiscard]] protocol::ClockSource clock_source() const override { return protocol::ClockSource::emulated; }

 private:
  friend class SimLink;
  enum class Direction { host_to_rig, rig_to_host };

  void boot();
  void reset();
  void schedule_poll();
  void schedule_keepalive();
  /// Hardware count (64-bit, unwrapped by the simulator, not by the firmware) at true time t.
  [[nodiscard]] double hw_ticks_at(SimTime t);
  [[nodiscard]] std::int64_t hw_count_at(SimTime t) { return static_cast<std::int64_t>(std::floor(hw_ticks_at(t))); }
  [[nodiscard]] SimTime true_time_of_count(std::int64_t count);
  void host_write(std::vector<std::uint8_t> bytes);
  void on_input_level(std::uint8_t channel, SimTime when, double level);
  /// Applies loss and corruption; returns the arrival time or nothing when lost.
  std::optional<SimTime> transit(Direction d, std::vector<std::uint8_t>& bytes);
  /// When a USB-UART bridge's latency timer next expires at or after `ready`.
  [[nodiscard]] SimTime next_bridge_flush(SimTime ready) const;

  sim::SimWorld& world_;
  SimRigParams params_;
  sim::Oscillator oscillator_;
  sim::Rng link_rng_;
  std::optional<firmware::FirmwareCore> core_;
  std::uint32_t boots_ = 0;
  std::uint64_t generation_ = 0;  // events of an earlier boot check it and do nothing
  std::int64_t boot_local_ns_ = 0;
  std::int64_t count_adjust_ = 0;  // set_counter() loads
  bool poll_pending_ = false;
  std::array<std::vector<sim::EventId>, kOutputs> armed_events_;  // active and inactive edge of the latest pulse
  std::array<bool, kOutputs> on_pending_{};
  std::array<double, kInputs> input_level_{};
  std::array<SimTime, 2> last_arrival_{};
  Duration rx_timer_phase_{0};
  SimLink* host_end_ = nullptr;
};

/// The host's end of the in-process link to a SimRig. Bytes arrive through events of the
/// simulated world, so poll() has nothing to do.
class SimLink final : public host::Link {
 public:
  explicit SimLink(SimRig& rig) : rig_(&rig) {}
  ~SimLink() override;
  [[nodiscard]] std::string name() const override { return "sim"; }

 protected:
  void do_write(std::span<const std::uint8_t> bytes) override;
  void do_poll(Duration /*max_wait*/) override {}
  void do_close() override;

 private:
  friend class SimRig;
  void arrive(HostTime when, std::span<const std::uint8_t> bytes) { deliver(when, bytes); }
  void unplug(double at_s);
  SimRig* rig_;
};

}  // namespace timerig::rig::sim_port
