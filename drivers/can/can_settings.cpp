#include <vector>

#include "drivers/can/can_bus_registry.hpp"

namespace timerig::can {

CanSettings parse_can_settings(const config::DeviceConfig& section, std::initializer_list<std::string_view> extra) {
  std::vector<std::string> keys = {"driver", "interface", "node_id", "bitrate"};
  keys.insert(keys.end(), extra.begin(), extra.end());
  section.node.expect_keys(keys);
  CanSettings s;
  s.interface = section.node.string_or("interface", s.interface);
  s.node_id = static_cast<std::uint8_t>(section.node.integer_or("node_id", 127, config::Range::between(1, 127)));
  s.bitrate = section.node.number_or("bitrate", 1e6, config::Range::between(10e3, 1e6));
  return s;
}

}  // namespace timerig::can
