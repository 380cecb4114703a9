#include "core/config/bench.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::config {

const std::vector<std::string>& Bench::device_kinds() {
  static const std::vector<std::string> kinds = {"rig", "camera", "led", "trigger", "pps", "can"};
  return kinds;
}

bool is_simulated_driver(const std::string& driver) { return driver == "mock" || driver == "sim" || driver == "rig"; }

Bench Bench::load(const std::string& path) { return parse(ConfigNode::load_file(path)); }

Bench Bench::parse(const ConfigNode& root) {
  root.expect_map("a bench: a map with `bench:` and one section per device");
  std::vector<std::string> allowed = {"bench", "description", "seed", "load", "procedures", "sim"};
  allowed.insert(allowed.end(), device_kinds().begin(), device_kinds().end());
  root.expect_keys(allowed);

  Bench bench(root);
  bench.file_ = root.file();
  bench.name_ = root.string("bench");
  bench.description_ = root.string_or("description", "");
  if (root.has("seed")) {
    bench.seed_ = static_cast<std::uint64_t>(root.integer("seed", Range::non_negative()));
  }
  for (const auto& kind : device_kinds()) {
    const auto section = root.optional_child(kind);
    if (!section) {
      continue;
    }
    section->expect_map(fmt::format("a device section with `driver:` (for {})", kind));
    std::string driver = section->string("driver");
    bench.devices_.emplace(kind, DeviceConfig{kind, std::move(driver), *section});
  }
  return bench;
}

const DeviceConfig& Bench::device(const std::string& kind) const {
  const auto it = devices_.find(kind);
  if (it == devices_.end()) {
    throw BadInput(fmt::format("{}: the bench has no `{}:` section, which this procedure needs", file_, kind));
  }
  return it->second;
}

bool Bench::fully_simulated() const {
  return std::all_of(devices_.begin(), devices_.end(),
                     [](const auto& kv) { return is_simulated_driver(kv.second.driver); });
}

}  // namespace timerig::config
