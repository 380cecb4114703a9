#include "procedures/pps/sim_rig_stand_in.hpp"

#include <cmath>
#include <random>

namespace timerig::pps {

namespace {
sim::OscillatorParams oscillator_params(const config::DeviceConfig& rig) {
  sim::OscillatorParams p;
  if (const auto mock = rig.mock()) {
    p.offset_s = mock->number_or("offset_s", 0.0);
    p.drift_ppm = mock->number_or("drift_ppm", 0.0, config::Range::between(-1000, 1000));
    p.random_walk_ppm = mock->number_or("random_walk_ppm", 0.0, config::Range::non_negative());
  }
  return p;
}

SimLinkParams link_params(const config::DeviceConfig& rig) {
  SimLinkParams p;
  const auto mock = rig.mock();
  if (!mock || !mock->has("link")) {
    return p;
  }
  const auto link = mock->child("link");
  p.latency = from_microseconds(link.number_or("latency_us", 400.0, config::Range::non_negative()));
  p.jitter = from_microseconds(link.number_or("jitter_us", 200.0, config::Range::non_negative()));
  p.spike_prob = link.number_or("spike_prob", 0.0, config::Range::probability());
  if (link.has("spike_ms")) {
    const auto spike = link.numbers("spike_ms", config::Range::non_negative());
    if (spike.size() != 2 || spike[0] > spike[1]) {
      link.fail("spike_ms", "a [min, max] pair of milliseconds");
    }
    p.spike_min_ms = spike[0];
    p.spike_max_ms = spike[1];
  }
  p.asymmetry = from_microseconds(link.number_or("asymmetry_us", 0.0));
  p.loss_prob = link.number_or("loss_prob", 0.0, config::Range::probability());
  return p;
}
}  // namespace

SimRigStandIn::SimRigStandIn(sim::SimWorld& world, const config::DeviceConfig& rig)
    : world_(world),
      serial_(rig.node.string_or("serial", "SIM-RIG")),
      clock_(oscillator_params(rig), world.rng("rig.oscillator")),
      link_(link_params(rig)),
      rng_(world.rng("rig.link")) {}

Duration SimRigStandIn::one_way(bool host_to_rig) {
  double ns = static_cast<double>(link_.latency.count());
  if (link_.jitter.count() > 0) {
    ns += std::exponential_distribution<double>(1.0 / static_cast<double>(link_.jitter.count()))(rng_.engine());
  }
  if (rng_.bernoulli(link_.spike_prob)) {
    ns += rng_.uniform(link_.spike_min_ms, link_.spike_max_ms) * 1e6;
  }
  if (host_to_rig) {
    ns += static_cast<double>(link_.asymmetry.count());
  }
  return Duration{std::llround(ns)};
}

void SimRigStandIn::start_exchange() {
  const SimTime t1 = world_.now();
  const SimTime t2 = t1 + one_way(true);
  const SimTime t3 = t2 + link_.turnaround;
  const SimTime t4 = t3 + one_way(false);
  if (rng_.bernoulli(link_.loss_prob)) {
    return;
  }
  const rig::SyncExchange x{sim::to_host(t1), RigTime::from_ns(clock_.local_ns(t2)),
                            RigTime::from_ns(clock_.local_ns(t3)), sim::to_host(t4)};
  world_.scheduler().schedule_at(t4, [this, x] { done_.push_back(x); });
}

std::unique_ptr<drivers::SimRigEdgeSource> SimRigStandIn::capture(int channel) {
  return std::make_unique<drivers::SimRigEdgeSource>(world_, clock_, channel);
}

}  // namespace timerig::pps
