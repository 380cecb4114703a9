#pragma once
// The RFC 2783 PPS API on a Linux /dev/ppsN (timepps.h from pps-tools). The kernel keeps the last
// assert and clear stamps with their sequence numbers; every fetch returns them, so a reader that
// polls slower than the pulses sees a sequence jump: those edges are counted as lost, never invented.
//
// The kernel stamps PPS events on CLOCK_REALTIME; canonical time is CLOCK_MONOTONIC. The caller
// hands in the realtime - monotonic offset (measured once by the CLI, a constant in tests), which
// keeps the clocks constructor arguments.
//
// PpsApi is the seam at the ioctl boundary: TimeppsApi calls the real time_pps_* functions; tests
// give a scripted kernel.

#include <sys/timepps.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "drivers/edges/edge.hpp"

namespace timerig::drivers {

class PpsApi {
 public:
  virtual ~PpsApi() = default;
  /// PPS_GETCAP: the mode bits the source supports.
  virtual int capabilities() = 0;
  /// PPS_SETPARAMS with the given capture mode bits.
  virtual void set_mode(int mode) = 0;
  /// PPS_FETCH: the current kernel info, waiting at most `timeout` for a new event
  /// (returns nullopt on timeout).
  virtual std::optional<pps_info_t> fetch(Duration timeout) = 0;
};

/// The real API on an open /dev/ppsN.
class TimeppsApi final : public PpsApi {
 public:
  explicit TimeppsApi(const std::string& device_path);
  ~TimeppsApi() override;
  TimeppsApi(const TimeppsApi&) = delete;
  TimeppsApi& operator=(const TimeppsApi&) = delete;
  int capabilities() override;
  void set_mode(int mode) override;
  std::optional<pps_info_t> fetch(Duration timeout) override;

 private:
  std::string path_;
  int fd_ = -1;
  pps_handle_t handle_{};
};

struct Rfc2783Options {
  bool capture_assert = true;
  bool capture_clear = false;
  /// The device's assert edge is the line's rising edge (false for inverted receivers).
  bool assert_is_rising = true;
  /// CLOCK_REALTIME - CLOCK_MONOTONIC at open time.
  Duration realtime_minus_monotonic{0};
  /// One sigma of a kernel stamp (kernel PPS stamps are good to about ±1 µs).
  Duration stamp_sigma = microseconds(1);
};

/// CLOCK_REALTIME - CLOCK_MONOTONIC now (the bracketing read of both clocks, narrowest of 5).
Duration measure_realtime_minus_monotonic();

class Rfc2783Source final : public HostEdgeSource {
 public:
  Rfc2783Source(std::string name, std::unique_ptr<PpsApi> api, Rfc2783Options options);
  [[nodiscard]] std::string name() const override { return name_; }
  /// Fetches once (waiting at most `timeout`) and queues any new assert/clear edges.
  void poll(Duration timeout);
  std::vector<HostEdge> take_edges() override;
  [[nodiscard]] std::uint64_t lost_edges() const override { return lost_; }

 private:
  void accept(unsigned long sequence, const timespec& stamp, bool is_assert, std::optional<unsigned long>& last);
  std::string name_;
  std::unique_ptr<PpsApi> api_;
  Rfc2783Options options_;
  std::optional<unsigned long> last_assert_;
  std::optional<unsigned long> last_clear_;
  std::vector<HostEdge> pending_;
  std::uint64_t lost_ = 0;
};

}  // namespace timerig::drivers
