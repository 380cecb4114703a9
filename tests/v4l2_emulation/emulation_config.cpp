#include "tests/v4l2_emulation/emulation_config.hpp"

#include "core/config/config_node.hpp"

namespace timerig::test::v4l2_emulation {

std::uint32_t fourcc_from_name(const std::string& name) {
  std::uint32_t code = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto c = static_cast<std::uint8_t>(i < name.size() ? name[i] : ' ');
    code |= static_cast<std::uint32_t>(c) << (8 * i);
  }
  return code;
}

EmulationConfig load_emulation_config(const std::string& path) {
  using config::Range;
  const auto root = config::ConfigNode::load_file(path);
  root.expect_map();
  root.expect_keys({"video", "subdevice", "serial", "formats", "multiplanar", "stride_padding", "drop_sequences",
                    "truth", "seed", "sensor", "rig"});
  EmulationConfig c;
  c.video = root.string("video");
  c.subdevice = root.string_or("subdevice", "");
  c.serial = root.string_or("serial", "");
  for (const auto& item : root.child("formats").items()) {
    const std::string name = item.as_string();
    if (name.size() != 4) {
      item.fail_here("a fourcc of four characters (YUYV, MJPG, ...)");
    }
    c.formats.push_back(fourcc_from_name(name));
  }
  if (c.formats.empty()) {
    root.fail("formats", "at least one fourcc");
  }
  c.multiplanar = root.boolean_or("multiplanar", false);
  c.stride_padding = static_cast<std::size_t>(root.integer_or("stride_padding", 0, Range::between(0, 4096)));
  if (const auto drops = root.optional_child("drop_sequences")) {
    for (const auto& item : drops->items()) {
      c.drop_sequences.push_back(static_cast<std::uint64_t>(item.as_number(Range::non_negative())));
    }
  }
  c.truth = root.string_or("truth", "");
  c.seed = static_cast<std::uint64_t>(root.integer_or("seed", 1, Range::non_negative()));
  c.sensor = drivers::camera::MockCameraParams::parse(root.child("sensor"));
  if (const auto rig = root.optional_child("rig")) {
    rig->expect_map();
    rig->expect_keys({"drift_ppm", "led_channel"});
    c.rig.drift_ppm = rig->number_or("drift_ppm", 0.0, Range::between(-1000, 1000));
    c.rig.led_channel = static_cast<int>(rig->integer_or("led_channel", 0, Range::between(0, 3)));
  }
  return c;
}

}  // namespace timerig::test::v4l2_emulation
