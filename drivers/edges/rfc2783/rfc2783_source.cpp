#include "drivers/edges/rfc2783/rfc2783_source.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <utility>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

#include <fmt/format.h>

#include "core/device/access_hint.hpp"
#include "core/errors.hpp"
#include "core/time/clock.hpp"

namespace timerig::drivers {

namespace {
[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw DeviceError(path + ": " + what + ": " + std::strerror(errno), errno == ENODEV);
}

std::string capture_names(int mode) {
  const bool a = (mode & PPS_CAPTUREASSERT) != 0;
  const bool c = (mode & PPS_CAPTURECLEAR) != 0;
  return a && c ? "assert and clear capture" : a ? "assert capture" : "clear capture";
}
}  // namespace

TimeppsApi::TimeppsApi(const std::string& device_path) : path_(device_path) {
  // Fetching and reading the parameters need only read access: a group that may read the device
  // (the README's udev rule) is enough.
  fd_ = ::open(device_path.c_str(), O_RDWR);
  if (fd_ < 0 && errno == EACCES) {
    fd_ = ::open(device_path.c_str(), O_RDONLY);
  }
  if (fd_ < 0) {
    if (errno == EACCES || errno == EPERM) {
      const int err = errno;
      const std::string hint = device_access_hint(device_path);
      throw DeviceError(
          fmt::format("{}: cannot open: {}{}: add this user to the device's group, or install the "
                      "udev rule for /dev/pps* (see the README's rig section)",
                      path_, std::strerror(err), hint.empty() ? "" : " (" + hint + ")"));
    }
    fail(path_, "cannot open");
  }
  if (time_pps_create(fd_, &handle_) != 0) {
    ::close(fd_);
    fail(path_, "not a PPS source (time_pps_create)");
  }
}

TimeppsApi::~TimeppsApi() {
  if (fd_ >= 0) {
    time_pps_destroy(handle_);
  }
}

int TimeppsApi::capabilities() {
  int mode = 0;
  if (time_pps_getcap(handle_, &mode) != 0) {
    fail(path_, "time_pps_getcap");
  }
  return mode;
}

pps_params_t TimeppsApi::params() {
  pps_params_t params{};
  if (time_pps_getparams(handle_, &params) != 0) {
    fail(path_, "time_pps_getparams");
  }
  return params;
}

int TimeppsApi::set_params(const pps_params_t& params) {
  pps_params_t copy = params;
  return time_pps_setparams(handle_, &copy) == 0 ? 0 : errno;
}

std::optional<pps_info_t> TimeppsApi::fetch(Duration timeout) {
  pps_info_t info{};
  const timespec ts{static_cast<time_t>(timeout.count() / 1000000000), static_cast<long>(timeout.count() % 1000000000)};
  if (time_pps_fetch(handle_, PPS_TSFMT_TSPEC, &info, &ts) != 0) {
    if (errno == ETIMEDOUT || errno == EINTR) {
      return std::nullopt;
    }
    fail(path_, "time_pps_fetch");
  }
  return info;
}

Duration measure_realtime_minus_monotonic() {
  const MonotonicHostClock monotonic;
  return SystemRealtimeClock(monotonic).read().realtime_minus_host;
}

Rfc2783Source::Rfc2783Source(std::string name, std::unique_ptr<PpsApi> api, Rfc2783Options options,
                             std::unique_ptr<RealtimeClock> realtime)
    : name_(std::move(name)), api_(std::move(api)), options_(options), realtime_(std::move(realtime)) {
  int wanted = 0;
  if (options_.capture_assert) {
    wanted |= PPS_CAPTUREASSERT;
  }
  if (options_.capture_clear) {
    wanted |= PPS_CAPTURECLEAR;
  }
  const int caps = api_->capabilities();
  if ((caps & wanted) != wanted) {
    throw DeviceError(fmt::format("{}: the PPS source cannot do {} (capabilities 0x{:x})", name_, capture_names(wanted),
                                  static_cast<unsigned>(caps)));
  }
  // chrony or gpsd may be using this device: when it already captures what we need, its
  // parameters stay exactly as they are.
  pps_params_t params = api_->params();
  if ((params.mode & wanted) == wanted) {
    return;
  }
  const int missing = wanted & ~params.mode;
  params.mode |= wanted | PPS_TSFMT_TSPEC;  // adds our edges, keeps every bit another consumer set
  if (const int err = api_->set_params(params); err != 0) {
    if (err == EPERM || err == EACCES) {
      throw DeviceError(fmt::format(
          "{}: {} is off on this device, and turning it on (PPS_SETPARAMS) needs CAP_SYS_TIME, which this "
          "process lacks: let the time daemon that uses this PPS turn it on (chrony's refclock PPS, gpsd), or "
          "grant the capability (setcap cap_sys_time+ep timerig), or enable it once as root (ppstest {})",
          name_, capture_names(missing), name_));
    }
    throw DeviceError(
        fmt::format("{}: setting the capture mode (PPS_SETPARAMS) failed: {}", name_, std::strerror(err)));
  }
  set_capture_mode_ = true;
}

void Rfc2783Source::accept(unsigned long sequence, const timespec& stamp, bool is_assert,
                           std::optional<unsigned long>& last, const RealtimeReading& before,
                           const RealtimeReading& after) {
  if (last && sequence == *last) {
    return;  // nothing new on this edge
  }
  // The first fetch reports whatever the kernel held before we opened: a baseline, not an edge.
  if (!last) {
    last = sequence;
    return;
  }
  lost_ += sequence - *last - 1;  // the kernel overwrote these before we fetched
  last = sequence;
  HostEdge e;
  e.canonical = host_time_from_realtime(stamp, before, after);
  e.source = e.canonical;
  e.canonical_valid = true;
  e.uncertainty = options_.stamp_sigma;
  e.polarity = (is_assert == options_.assert_is_rising) ? Polarity::rising : Polarity::falling;
  e.sequence = sequence;
  e.source_name = name_;
  pending_.push_back(e);
}

void Rfc2783Source::poll(Duration timeout) {
  const RealtimeReading before = realtime_->read();
  const auto info = api_->fetch(timeout);
  if (!info) {
    return;
  }
  const RealtimeReading after = realtime_->read();
  if (options_.capture_assert) {
    accept(info->assert_sequence, info->assert_timestamp, true, last_assert_, before, after);
  }
  if (options_.capture_clear) {
    accept(info->clear_sequence, info->clear_timestamp, false, last_clear_, before, after);
  }
}

std::vector<HostEdge> Rfc2783Source::take_edges() {
  std::sort(pending_.begin(), pending_.end(),
            [](const HostEdge& a, const HostEdge& b) { return a.canonical < b.canonical; });
  return std::exchange(pending_, {});
}

}  // namespace timerig::drivers
