#include "drivers/gpio/gpiod_edge_source.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>

#include "core/errors.hpp"
#include "core/time/clock.hpp"

namespace timerig::drivers {

namespace {
[[noreturn]] void fail(const std::string& what) {
  const int e = errno;
  throw DeviceError(what + ": " + std::strerror(e), e == ENODEV || e == ENXIO);
}
}  // namespace

GpiodEdgeSource::GpiodEdgeSource(GpiodEdgeOptions options)
    : options_(std::move(options)), name_(options_.chip + ":" + std::to_string(options_.offset)) {
  chip_ = gpiod_chip_open_lookup(options_.chip.c_str());
  if (chip_ == nullptr) {
    fail("gpiod: cannot open chip " + options_.chip);
  }
  line_ = gpiod_chip_get_line(chip_, options_.offset);
  if (line_ == nullptr) {
    gpiod_chip_close(chip_);
    fail("gpiod: " + name_ + ": no such line");
  }
  int rc = -1;
  switch (options_.edges) {
    case EdgeRequest::rising:
      rc = gpiod_line_request_rising_edge_events(line_, options_.consumer.c_str());
      break;
    case EdgeRequest::falling:
      rc = gpiod_line_request_falling_edge_events(line_, options_.consumer.c_str());
      break;
    case EdgeRequest::both:
      rc = gpiod_line_request_both_edges_events(line_, options_.consumer.c_str());
      break;
  }
  if (rc != 0) {
    gpiod_chip_close(chip_);
    fail("gpiod: " + name_ + ": cannot request edge events");
  }
}

GpiodEdgeSource::~GpiodEdgeSource() {
  if (chip_ != nullptr) {
    gpiod_chip_close(chip_);  // releases the line request too
  }
}

EdgeLosses GpiodEdgeSource::losses() const {
  return EdgeLosses{std::nullopt,
                    "libgpiod v1: the kernel's event FIFO (16 events per line) drops events while full and "
                    "reports nothing; gaps in a periodic train may be this observer's losses",
                    train_gaps_};
}

void GpiodEdgeSource::count_train_gap(HostTime stamp, Polarity polarity) {
  auto& last = last_of_polarity_[polarity == Polarity::rising ? 0 : 1];
  if (options_.expected_period && last) {
    const double periods = to_seconds(stamp - *last) / to_seconds(*options_.expected_period);
    const double whole = std::round(periods);
    // Within a quarter period of a whole number of periods, two or more: the edges between are missing.
    if (whole >= 2 && std::abs(periods - whole) < 0.25) {
      train_gaps_ += static_cast<std::uint64_t>(whole) - 1;
    }
  }
  last = stamp;
}

void GpiodEdgeSource::accept(HostTime stamp, Polarity polarity) {
  if (last_accepted_ && stamp - *last_accepted_ < options_.debounce) {
    ++bounces_;
    return;
  }
  last_accepted_ = stamp;
  count_train_gap(stamp, polarity);
  HostEdge e;
  e.source = stamp;
  e.canonical = stamp;
  e.canonical_valid = true;
  e.uncertainty = options_.stamp_sigma;
  e.polarity = polarity;
  e.sequence = ++sequence_;
  e.source_name = name_;
  pending_.push_back(e);
}

void GpiodEdgeSource::poll(Duration timeout) {
  timespec ts{static_cast<time_t>(timeout.count() / 1000000000), static_cast<long>(timeout.count() % 1000000000)};
  for (;;) {
    const int rc = gpiod_line_event_wait(line_, &ts);
    if (rc < 0) {
      if (errno == EINTR) {
        return;
      }
      fail("gpiod: " + name_ + ": waiting for events");
    }
    if (rc == 0) {
      return;
    }
    gpiod_line_event ev{};
    if (gpiod_line_event_read(line_, &ev) != 0) {
      fail("gpiod: " + name_ + ": reading an event");
    }
    const HostTime stamp = host_time_from_timespec(ev.ts) - options_.realtime_minus_monotonic;
    accept(stamp, ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE ? Polarity::rising : Polarity::falling);
    ts = {0, 0};  // drain whatever else is already queued, without waiting again
  }
}

}  // namespace timerig::drivers
