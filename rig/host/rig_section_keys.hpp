#pragma once
// The keys every `rig:` section takes whatever its driver (open_rig reads them), beside each
// driver's own, so that a key added for all drivers is added here once.

#include <string>
#include <vector>

namespace timerig::rig::host {

inline const std::vector<std::string> kAnyDriverRigKeys = {"lead_time_ms", "converge_us"};

/// A driver's own keys plus kAnyDriverRigKeys, for ConfigNode::expect_keys.
inline std::vector<std::string> rig_section_keys(std::vector<std::string> driver_keys) {
  driver_keys.insert(driver_keys.end(), kAnyDriverRigKeys.begin(), kAnyDriverRigKeys.end());
  return driver_keys;
}

}  // namespace timerig::rig::host
