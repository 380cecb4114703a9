#include "drivers/edges/rfc2783/rfc2783_source.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <utility>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <ctime>

#include "core/errors.hpp"
#include "core/time/clock.hpp"

namespace timerig::drivers {

namespace {
[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw DeviceError(path + ": " + what + ": " + std::strerror(errno), errno == ENODEV);
}
}  // namespace

TimeppsApi::TimeppsApi(const std::string& device_path) : path_(device_path) {
  fd_ = ::open(device_path.c_str(), O_RDWR);
  if (fd_ < 0) {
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

void TimeppsApi::set_mode(int mode) {
  pps_params_t params{};
  if (time_pps_getparams(handle_, &params) != 0) {
    fail(path_, "time_pps_getparams");
  }
  params.mode = mode | PPS_TSFMT_TSPEC;
  if (time_pps_setparams(handle_, &params) != 0) {
    fail(path_, "time_pps_setparams");
  }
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
  auto ns = [](const timespec& ts) { return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec; };
  std::int64_t best_width = INT64_MAX;
  std::int64_t best = 0;
  for (int i = 0; i < 5; ++i) {
    timespec m0{};
    timespec r{};
    timespec m1{};
    clock_gettime(CLOCK_MONOTONIC, &m0);
    clock_gettime(CLOCK_REALTIME, &r);
    clock_gettime(CLOCK_MONOTONIC, &m1);
    const std::int64_t width = ns(m1) - ns(m0);
    if (width < best_width) {
      best_width = width;
      best = ns(r) - (ns(m0) + width / 2);
    }
  }
  return Duration{best};
}

Rfc2783Source::Rfc2783Source(std::string name, std::unique_ptr<PpsApi> api, Rfc2783Options options)
    : name_(std::move(name)), api_(std::move(api)), options_(options) {
  int wanted = 0;
  if (options_.capture_assert) {
    wanted |= PPS_CAPTUREASSERT;
  }
  if (options_.capture_clear) {
    wanted |= PPS_CAPTURECLEAR;
  }
  const int caps = api_->capabilities();
  if ((caps & wanted) != wanted) {
    throw DeviceError(name_ + ": the PPS source cannot capture the requested edges (caps 0x" + std::to_string(caps) +
                      ")");
  }
  api_->set_mode(wanted);
}

void Rfc2783Source::accept(unsigned long sequence, const timespec& stamp, bool is_assert,
                           std::optional<unsigned long>& last) {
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
  e.canonical = host_time_from_timespec(stamp) - options_.realtime_minus_monotonic;
  e.source = e.canonical;
  e.canonical_valid = true;
  e.uncertainty = options_.stamp_sigma;
  e.polarity = (is_assert == options_.assert_is_rising) ? Polarity::rising : Polarity::falling;
  e.sequence = sequence;
  e.source_name = name_;
  pending_.push_back(e);
}

void Rfc2783Source::poll(Duration timeout) {
  const auto info = api_->fetch(timeout);
  if (!info) {
    return;
  }
  if (options_.capture_assert) {
    accept(info->assert_sequence, info->assert_timestamp, true, last_assert_);
  }
  if (options_.capture_clear) {
    accept(info->clear_sequence, info->clear_timestamp, false, last_clear_);
  }
}

std::vector<HostEdge> Rfc2783Source::take_edges() {
  std::sort(pending_.begin(), pending_.end(),
            [](const HostEdge& a, const HostEdge& b) { return a.canonical < b.canonical; });
  return std::exchange(pending_, {});
}

}  // namespace timerig::drivers
