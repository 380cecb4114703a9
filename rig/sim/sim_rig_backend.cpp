// `rig: {driver: sim, serial: ..., mock: {...}}`: the firmware core on the simulated clock behind a
// simulated link (sim_rig_config.hpp for its truth), on a fully simulated bench.

#include "rig/host/rig_link_registry.hpp"
#include "rig/host/rig_section_keys.hpp"
#include "rig/sim/sim_rig.hpp"

namespace timerig::rig::host {

RigLinkBackend sim_rig_link_backend() {
  return {"sim", [](const config::DeviceConfig& section, const config::Bench&) -> RigLinkRegistry::Opener {
            auto params = sim_port::SimRigParams::parse(section.node, kAnyDriverRigKeys);
            return [section, params](Runtime& runtime) {
              sim::SimWorld* world = runtime.world();
              if (world == nullptr) {
                section.node.fail("driver", "a driver of real hardware: the sim rig needs a simulated bench");
              }
              const bool boots_now = params.boot_at_s <= runtime.now().seconds() + 1e-3;
              auto rig = std::make_shared<sim_port::SimRig>(*world, params);
              RigLink link;
              link.link = rig->make_link();
              link.truth = rig.get();
              link.owner = std::move(rig);
              link.greet_now = boots_now;
              return link;
            };
          }};
}

}  // namespace timerig::rig::host
