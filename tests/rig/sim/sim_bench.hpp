#pragma once
// Builds small benches with a simulated rig for the host-driver tests.

#include <string>

#include "core/config/bench.hpp"
#include "core/config/config_node.hpp"

namespace timerig::rig::testing {

/// A bench whose rig section is `rig_yaml` (indented under `rig:`).
inline config::Bench sim_bench(const std::string& rig_yaml) {
  return config::Bench::parse(config::ConfigNode::from_string("bench: test\nrig:\n" + rig_yaml, "test-bench.yaml"));
}

}  // namespace timerig::rig::testing
