#include "tests/v4l2_emulation/host_time_rig.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/eventfd.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace timerig::test::v4l2_emulation {

namespace {
std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}
}  // namespace

HostTimeRig::HostTimeRig(const RigConfig& config, LedTimeline& led) : config_(config), led_(led) {
  if (openpty(&master_, &slave_, nullptr, nullptr, nullptr) != 0) {
    throw std::runtime_error(std::string("emulated rig: openpty: ") + std::strerror(errno));
  }
  // Raw from the start: the line discipline must neither echo the firmware's bytes back to it nor
  // hold them for a newline before the host's serial driver sets the terminal up.
  termios tio{};
  tcgetattr(slave_, &tio);
  cfmakeraw(&tio);
  tcsetattr(slave_, TCSANOW, &tio);
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  terminal_ = ptsname(master_);
  received_event_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  epoch_ns_ = monotonic_ns();
  core_.emplace(*this, rig::firmware::FirmwareVersion{0, 1, 0});
  core_->boot();
  thread_ = std::thread([this] { run(); });
}

HostTimeRig::~HostTimeRig() {
  stop_ = true;
  if (thread_.joinable()) {
    thread_.join();
  }
  close(master_);
  close(slave_);
  close(received_event_);
}

void HostTimeRig::receive(const std::uint8_t* data, std::size_t length, std::int64_t at_ns) {
  {
    std::lock_guard lock(received_mutex_);
    received_.push_back({std::vector<std::uint8_t>(data, data + length), at_ns});
  }
  const std::uint64_t one = 1;
  (void)!write(received_event_, &one, sizeof one);
}

std::int64_t HostTimeRig::count_at(std::int64_t host_ns) const {
  const double ticks = static_cast<double>(host_ns - epoch_ns_) * (1.0 + config_.drift_ppm * 1e-6) *
                       static_cast<double>(config_.timer_hz) * 1e-9;
  return static_cast<std::int64_t>(std::floor(ticks)) + count_adjust_;
}

std::int64_t HostTimeRig::host_ns_of(std::int64_t count) const {
  const double ns = static_cast<double>(count - count_adjust_) * 1e9 / static_cast<double>(config_.timer_hz) /
                    (1.0 + config_.drift_ppm * 1e-6);
  return epoch_ns_ + static_cast<std::int64_t>(std::ceil(ns));
}

std::uint32_t HostTimeRig::counter() { return static_cast<std::uint32_t>(count_at(monotonic_ns()) & 0xFFFFFFFFLL); }

void HostTimeRig::set_counter(std::uint32_t value) {
  const std::int64_t now = count_at(monotonic_ns());
  count_adjust_ += static_cast<std::int64_t>(value) - (now & 0xFFFFFFFFLL);
}

bool HostTimeRig::arm_pulse(std::uint8_t channel, std::uint32_t at_counter, std::uint32_t width_ticks,
                            bool /*active_low*/) {
  if (channel >= kOutputs || armed_[channel]) {
    return false;
  }
  const std::int64_t now_ns = monotonic_ns();
  const std::int64_t count_now = count_at(now_ns);
  const auto ahead = static_cast<std::int64_t>((at_counter - static_cast<std::uint32_t>(count_now)) & 0xFFFFFFFFU);
  // A compare already behind the counter (a late thread) fires at once.
  const std::int64_t on_count = ahead < (1LL << 31) ? count_now + ahead : count_now;
  Armed armed{on_count, width_ticks, 0};
  if (channel == config_.led_channel) {
    const std::int64_t on_ns = std::max(now_ns, host_ns_of(on_count));
    const std::int64_t off_ns = on_ns + static_cast<std::int64_t>(static_cast<double>(width_ticks) * 1e9 /
                                                                  static_cast<double>(config_.timer_hz));
    armed.led_pulse = led_.add(on_ns, off_ns);
  }
  armed_[channel] = armed;
  return true;
}

void HostTimeRig::disarm_pulse(std::uint8_t channel) {
  if (channel < kOutputs && armed_[channel]) {
    if (armed_[channel]->led_pulse != 0) {
      led_.withdraw(armed_[channel]->led_pulse);
    }
    armed_[channel].reset();
  }
}

void HostTimeRig::link_write(const std::uint8_t* data, std::size_t length) {
  std::size_t done = 0;
  while (done < length && !stop_) {
    const ssize_t n = write(master_, data + done, length - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{master_, POLLOUT, 0};
      poll(&p, 1, 10);
    } else {
      return;  // the host end is gone
    }
  }
}

void HostTimeRig::serial(char out[rig::firmware::kSerialLength]) const {
  std::memset(out, 0, rig::firmware::kSerialLength);
  std::memcpy(out, "EMU-RIG-0001", 12);
}

void HostTimeRig::run() {
  while (!stop_) {
    // Sleep until host bytes arrive or the next armed edge is due (at most 20 ms, the main loop).
    std::int64_t wake_ns = monotonic_ns() + 20'000'000;
    for (const auto& a : armed_) {
      if (a) {
        wake_ns = std::min(wake_ns, host_ns_of(a->on_count));
      }
    }
    const std::int64_t wait_ns = std::max<std::int64_t>(0, wake_ns - monotonic_ns());
    const timespec timeout{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
    pollfd p{received_event_, POLLIN, 0};
    ppoll(&p, 1, &timeout, nullptr);
    std::uint64_t ignored = 0;
    (void)!read(received_event_, &ignored, sizeof ignored);
    const std::int64_t now_ns = monotonic_ns();
    for (std::uint8_t ch = 0; ch < kOutputs; ++ch) {
      if (armed_[ch] && host_ns_of(armed_[ch]->on_count) <= now_ns) {
        const Armed a = *armed_[ch];
        armed_[ch].reset();
        core_->on_pulse_fired(ch, static_cast<std::uint32_t>(a.on_count & 0xFFFFFFFFLL), a.width);
      }
    }
    std::deque<Received> received;
    {
      std::lock_guard lock(received_mutex_);
      received.swap(received_);
    }
    for (const auto& r : received) {
      core_->on_rx(r.bytes.data(), r.bytes.size(), static_cast<std::uint32_t>(count_at(r.at_ns) & 0xFFFFFFFFLL));
    }
    core_->poll();
  }
}

}  // namespace timerig::test::v4l2_emulation
