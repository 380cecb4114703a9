#pragma once
// The rig on the host clock, for the emulated bench: the real firmware core over a HAL whose timer
// is CLOCK_MONOTONIC (scaled by the configured drift, at timer_hz), whose link is a
// pseudo-terminal (the host's serial driver opens the other end), and whose output channel
// `led_channel` lights the emulated LED. The host reaches it through the rig protocol and its clock
// sync exactly as it reaches the board; the HAL knows the host instant of every edge it fires,
// which is the ground truth the emulated camera renders.
//
// Host to rig, the bytes the host writes to the terminal are taken from its write() (the shim
// hands them over with the instant they were written) and given to the core with the counter of
// that instant, as the board's UART stamps a frame's last byte; the rig thread's own scheduling
// delay then never enters a timesync exchange. Rig to host, replies go out through the terminal.
// All firmware-core calls happen on the rig's own thread. A pulse armed late (the thread was not
// scheduled in time) fires when it is armed, and is reported with the counter it really fired at.

#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "rig/firmware/core/firmware_core.hpp"
#include "rig/firmware/core/hal.hpp"
#include "tests/v4l2_emulation/emulation_config.hpp"
#include "tests/v4l2_emulation/led_timeline.hpp"

namespace timerig::test::v4l2_emulation {

class HostTimeRig final : public rig::firmware::Hal {
 public:
  static constexpr std::uint8_t kOutputs = 4;

  HostTimeRig(const RigConfig& config, LedTimeline& led);
  ~HostTimeRig();
  HostTimeRig(const HostTimeRig&) = delete;
  HostTimeRig& operator=(const HostTimeRig&) = delete;

  /// The pseudo-terminal's device path, which the host opens in place of the bench's serial port.
  [[nodiscard]] const std::string& terminal() const { return terminal_; }
  /// Bytes the host wrote to the terminal at host time `at_ns` (any thread).
  void receive(const std::uint8_t* data, std::size_t length, std::int64_t at_ns);

  // --- Hal ------------------------------------------------------------------------------------
  std::uint32_t counter() override;
  void set_counter(std::uint32_t value) override;
  [[nodiscard]] std::uint32_t timer_hz() const override { return config_.timer_hz; }
  [[nodiscard]] std::uint8_t counter_bits() const override { return 32; }
  [[nodiscard]] std::uint8_t output_channels() const override { return kOutputs; }
  bool arm_pulse(std::uint8_t channel, std::uint32_t at_counter, std::uint32_t width_ticks, bool active_low) override;
  void disarm_pulse(std::uint8_t channel) override;
  [[nodiscard]] std::uint32_t min_lead_ticks() const override { return 10; }
  [[nodiscard]] std::uint8_t input_channels() const override { return 2; }
  void configure_capture(std::uint8_t /*channel*/, std::uint8_t /*edges*/) override {}
  void link_write(const std::uint8_t* data, std::size_t length) override;
  [[nodiscard]] std::uint32_t boot_counter() const override { return 1; }
  void serial(char out[rig::firmware::kSerialLength]) const override;
  /// The host's monotonic clock stands in for a crystal: the counter is emulated.
  [[nodiscard]] rig::protocol::ClockSource clock_source() const override {
    return rig::protocol::ClockSource::emulated;
  }

 private:
  struct Armed {
    std::int64_t on_count = 0;  ///< extended count of the active edge
    std::uint32_t width = 0;
    std::uint64_t led_pulse = 0;  ///< its pulse in the LED timeline (0: not the LED's channel)
  };
  void run();
  [[nodiscard]] std::int64_t count_at(std::int64_t host_ns) const;
  [[nodiscard]] std::int64_t host_ns_of(std::int64_t count) const;

  RigConfig config_;
  LedTimeline& led_;
  int master_ = -1;
  int slave_ = -1;
  std::string terminal_;
  std::int64_t epoch_ns_ = 0;
  std::int64_t count_adjust_ = 0;
  std::array<std::optional<Armed>, kOutputs> armed_{};
  std::optional<rig::firmware::FirmwareCore> core_;
  struct Received {
    std::vector<std::uint8_t> bytes;
    std::int64_t at_ns;
  };
  std::mutex received_mutex_;
  std::deque<Received> received_;
  int received_event_ = -1;  // eventfd: host bytes wait
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace timerig::test::v4l2_emulation
