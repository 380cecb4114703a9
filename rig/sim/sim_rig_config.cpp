#include "rig/sim/sim_rig_config.hpp"

#include <algorithm>

namespace timerig::rig::sim_port {

namespace {

SimLinkParams parse_link(const config::ConfigNode& link) {
  link.expect_map();
  link.expect_keys({"latency_us", "jitter_us", "spike_prob", "spike_ms", "asymmetry_us", "loss_prob", "corrupt_prob",
                    "spike_burst", "rx_latency_timer_ms"});
  SimLinkParams p;
  p.latency_us = link.number_or("latency_us", p.latency_us, config::Range::non_negative());
  p.jitter_us = link.number_or("jitter_us", p.jitter_us, config::Range::non_negative());
  p.spike_prob = link.number_or("spike_prob", p.spike_prob, config::Range::probability());
  if (link.has("spike_ms")) {
    const auto spike = link.numbers("spike_ms", config::Range::non_negative());
    if (spike.size() != 2 || spike[0] > spike[1]) {
      link.child("spike_ms").fail_here("[min, max] with 0 <= min <= max");
    }
    p.spike_min_ms = spike[0];
    p.spike_max_ms = spike[1];
  }
  p.asymmetry_us = link.number_or("asymmetry_us", p.asymmetry_us);
  if (p.latency_us + p.asymmetry_us < 0.0) {
    link.child("asymmetry_us").fail_here("a value >= -latency_us (" + std::to_string(p.latency_us) + ")");
  }
  p.loss_prob = link.number_or("loss_prob", p.loss_prob, config::Range::between(0.0, 0.99));
  p.corrupt_prob = link.number_or("corrupt_prob", p.corrupt_prob, config::Range::probability());
  p.rx_latency_timer_ms =
      link.number_or("rx_latency_timer_ms", p.rx_latency_timer_ms, config::Range::between(0.0, 255.0));
  if (const auto burst = link.optional_child("spike_burst")) {
    burst->expect_map();
    burst->expect_keys({"at_s", "duration_s", "spike_prob"});
    p.spike_burst = SimLinkParams::SpikeBurst{burst->number("at_s", config::Range::non_negative()),
                                              burst->number("duration_s", config::Range::positive()),
                                              burst->number("spike_prob", config::Range::probability())};
  }
  return p;
}

}  // namespace

SimRigParams SimRigParams::parse(const config::ConfigNode& rig_section, const std::vector<std::string>& extra_keys) {
  std::vector<std::string> keys = {"driver", "serial", "mock"};
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  rig_section.expect_keys(keys);
  SimRigParams p;
  p.serial = rig_section.string_or("serial", p.serial);
  if (p.serial.empty() || p.serial.size() > 15) {
    rig_section.child("serial").fail_here("a serial of 1 to 15 characters");
  }
  const auto mock = rig_section.optional_child("mock");
  if (!mock) {
    return p;
  }
  mock->expect_map();
  mock->expect_keys(
      {"offset_s", "drift_ppm", "random_walk_ppm", "timer_hz", "boot_at_s", "reset_at_s", "unplug_at_s", "link"});
  p.oscillator.offset_s = mock->number_or("offset_s", 0.0, config::Range::between(-1e6, 1e6));
  p.oscillator.drift_ppm = mock->number_or("drift_ppm", 0.0, config::Range::between(-1000.0, 1000.0));
  p.oscillator.random_walk_ppm = mock->number_or("random_walk_ppm", 0.0, config::Range::between(0.0, 10.0));
  // The keepalive poll (every 10 s) must see every wrap of the 32-bit counter: at most ~400 MHz.
  p.timer_hz = static_cast<std::uint32_t>(mock->integer_or("timer_hz", 1000000, config::Range::between(1000, 200e6)));
  p.boot_at_s = mock->number_or("boot_at_s", 0.0, config::Range::non_negative());
  if (mock->has("reset_at_s")) {
    p.reset_at_s = mock->numbers("reset_at_s", config::Range::non_negative());
    if (!std::is_sorted(p.reset_at_s.begin(), p.reset_at_s.end())) {
      mock->child("reset_at_s").fail_here("a list of times in increasing order");
    }
    for (std::size_t i = 0; i < p.reset_at_s.size(); ++i) {
      if (p.reset_at_s[i] < p.boot_at_s) {
        mock->child("reset_at_s")
            .items()[i]
            .fail_here("a reset time >= boot_at_s (" + std::to_string(p.boot_at_s) + ")");
      }
    }
  }
  if (mock->has("unplug_at_s")) {
    p.unplug_at_s = mock->number("unplug_at_s", config::Range::non_negative());
  }
  if (const auto link = mock->optional_child("link")) {
    p.link = parse_link(*link);
  }
  return p;
}

}  // namespace timerig::rig::sim_port
