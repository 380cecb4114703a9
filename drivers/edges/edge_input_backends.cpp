// The edge-input backends, one line each.

#include "drivers/edges/edge_input_registry.hpp"

namespace timerig::drivers {

const EdgeInputRegistry& edge_input_registry() {
  static const EdgeInputRegistry registry("edge input", {
                                                            rfc2783_edge_input_backend(),
                                                            gpiod_edge_input_backend(),
                                                            mock_pps_backend(),
                                                        });
  return registry;
}

}  // namespace timerig::drivers
