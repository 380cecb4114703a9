#include "drivers/gpio/gpiod_line_output.hpp"

#include <gpiod.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/errors.hpp"

namespace timerig::drivers {

GpiodOutputLine::GpiodOutputLine(const std::string& chip, unsigned offset, bool initial_high,
                                 const std::string& consumer)
    : name_(chip + ":" + std::to_string(offset)) {
  chip_ = gpiod_chip_open_lookup(chip.c_str());
  if (chip_ == nullptr) {
    throw DeviceError("gpiod: cannot open chip " + chip + ": " + std::strerror(errno));
  }
  line_ = gpiod_chip_get_line(chip_, offset);
  if (line_ == nullptr || gpiod_line_request_output(line_, consumer.c_str(), initial_high ? 1 : 0) != 0) {
    const int e = errno;
    gpiod_chip_close(chip_);
    throw DeviceError("gpiod: " + name_ + ": cannot request the line as an output: " + std::strerror(e));
  }
}

GpiodOutputLine::~GpiodOutputLine() {
  if (chip_ != nullptr) {
    gpiod_chip_close(chip_);
  }
}

void GpiodOutputLine::set(bool high) {
  if (gpiod_line_set_value(line_, high ? 1 : 0) != 0) {
    const int e = errno;
    throw DeviceError("gpiod: " + name_ + ": setting the line: " + std::strerror(e), e == ENODEV);
  }
}

HostPulseOutput::HostPulseOutput(LineDriver& line, const HostClock& clock, Duration set_latency_sigma)
    : line_(line), clock_(clock), sigma_(set_latency_sigma) {}

std::uint32_t HostPulseOutput::schedule(HostTime at, Duration width) {
  Pending p{next_id_++, at, width, false, {}};
  p.fired.id = p.id;
  p.fired.late = at < clock_.now();
  const auto pos =
      std::upper_bound(pending_.begin(), pending_.end(), at, [](HostTime t, const Pending& q) { return t < q.at; });
  pending_.insert(pos, p);
  return p.id;
}

std::optional<HostTime> HostPulseOutput::service() {
  // One wire: pulses run one after the other in the order they were asked for. A pulse whose time
  // comes while the one before it is still high (a late service) waits for that one's falling edge,
  // and is reported late, instead of merging with it into one long pulse.
  for (auto it = pending_.begin(); it != pending_.end();) {
    const HostTime due = it->rose ? it->fired.fired + it->width : it->at;
    if (clock_.now() < due) {
      return due;
    }
    if (!it->rose) {
      line_.set(true);
      it->fired.fired = clock_.now();
      it->fired.late = it->fired.late || it->at < last_fall_;  // it waited for the pulse before it
      it->fired.uncertainty = sigma_;
      it->rose = true;
      continue;  // the falling edge may be due already (a zero width)
    }
    line_.set(false);
    last_fall_ = clock_.now();
    it->fired.width = last_fall_ - it->fired.fired;
    fired_.push_back(it->fired);
    it = pending_.erase(it);
  }
  return std::nullopt;
}

}  // namespace timerig::drivers
