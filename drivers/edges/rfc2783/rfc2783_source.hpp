#pragma once
// The RFC 2783 PPS API on a Linux /dev/ppsN (timepps.h from pps-tools). The kernel keeps the last
// assert and clear stamps with their sequence numbers; every fetch returns them, so a reader that
// polls slower than the pulses sees a sequence jump: those edges are counted as lost, never invented.
//
// The kernel stamps PPS events on CLOCK_REALTIME; canonical time is the host clock. Each fetched
// stamp is converted with the realtime offset read around its own fetch (a RealtimeClock handed in,
// scripted in tests), so a step of the system clock or a leap second moves no stamp.
//
// The device may already be in use by chrony or gpsd: its parameters are read first and set only
// when a capture edge we need is off, keeping every other mode bit as found. Setting them needs
// CAP_SYS_TIME; the error says so, and what else would do.
//
// PpsApi is the seam at the ioctl boundary: TimeppsApi calls the real time_pps_* functions; tests
// give a scripted kernel.

#include <sys/timepps.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/time/realtime_stamps.hpp"
#include "drivers/edges/edge.hpp"

namespace timerig::drivers {

class PpsApi {
 public:
  virtual ~PpsApi() = default;
  /// PPS_GETCAP: the mode bits the source supports.
  virtual int capabilities() = 0;
  /// PPS_GETPARAMS: the parameters in force (another consumer may have set them).
  virtual pps_params_t params() = 0;
  /// PPS_SETPARAMS. Returns 0, or the errno of the refusal (EPERM without CAP_SYS_TIME).
  virtual int set_params(const pps_params_t& params) = 0;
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
  pps_params_t params() override;
  int set_params(const pps_params_t& params) override;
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
  /// One sigma of a kernel stamp (kernel PPS stamps are good to about ±1 µs).
  Duration stamp_sigma = microseconds(1);
};

/// CLOCK_REALTIME - CLOCK_MONOTONIC now (the bracketing read of both clocks, narrowest of 5).
Duration measure_realtime_minus_monotonic();

class Rfc2783Source final : public HostEdgeSource {
 public:
  /// Throws DeviceError when the source cannot capture the requested edges or they are off and
  /// cannot be turned on (naming the capability that is missing).
  Rfc2783Source(std::string name, std::unique_ptr<PpsApi> api, Rfc2783Options options,
                std::unique_ptr<RealtimeClock> realtime);
  [[nodiscard]] std::string name() const override { return name_; }
  /// Fetches once (waiting at most `timeout`) and queues any new assert/clear edges.
  void poll(Duration timeout);
  std::vector<HostEdge> take_edges() override;
  [[nodiscard]] std::uint64_t lost_edges() const override { return lost_; }
  /// True when this source turned capture on; false when it found the device capturing already
  /// and left its parameters as they were.
  [[nodiscard]] bool set_capture_mode() const { return set_capture_mode_; }

 private:
  void accept(unsigned long sequence, const timespec& stamp, bool is_assert, std::optional<unsigned long>& last,
              const RealtimeReading& before, const RealtimeReading& after);
  std::string name_;
  std::unique_ptr<PpsApi> api_;
  Rfc2783Options options_;
  std::unique_ptr<RealtimeClock> realtime_;
  bool set_capture_mode_ = false;
  std::optional<unsigned long> last_assert_;
  std::optional<unsigned long> last_clear_;
  std::vector<HostEdge> pending_;
  std::uint64_t lost_ = 0;
};

}  // namespace timerig::drivers
