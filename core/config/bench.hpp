#pragma once
// A bench file names, for each device the rig session uses, its backend and parameters:
//
//   bench: lab-a-mock
//   rig:    {driver: sim, serial: SIM-0001, mock: {offset_s: 12.5, drift_ppm: 23}}
//   camera: {driver: mock, model: acme-cam-1, mock: {fps: 30, exposure_us: 4000}}
//
// This layer checks the bench's shape (known device kinds, each with a `driver`); each backend
// checks its own section (its parse step, which a session runs when it starts and `timerig
// validate` runs alone), with the same file:line:key errors.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/config/config_node.hpp"

namespace timerig::config {

struct DeviceConfig {
  std::string kind;    ///< "rig", "camera", ...
  std::string driver;  ///< "sim", "mock", "v4l2", ...
  ConfigNode node;     ///< the whole section, `driver` included

  /// The `mock:` block (ground-truth parameters of a simulated device), if any.
  [[nodiscard]] std::optional<ConfigNode> mock() const { return node.optional_child("mock"); }
};

class Bench {
 public:
  static Bench load(const std::string& path);
  static Bench parse(const ConfigNode& root);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const std::string& description() const { return description_; }
  [[nodiscard]] std::optional<std::uint64_t> seed() const { return seed_; }
  [[nodiscard]] bool has(const std::string& kind) const { return devices_.count(kind) != 0; }
  /// The device section, or a BadInput naming the file and the missing section.
  [[nodiscard]] const DeviceConfig& device(const std::string& kind) const;
  [[nodiscard]] const std::map<std::string, DeviceConfig>& devices() const { return devices_; }
  /// The root node, for procedure-level sections (`load:` generators, `procedures:` defaults).
  [[nodiscard]] const ConfigNode& root() const { return root_; }
  /// True when every device is simulated (mock/sim drivers): the session runs on the sim clock.
  [[nodiscard]] bool fully_simulated() const;

  /// Device kinds a bench may name.
  static const std::vector<std::string>& device_kinds();

 private:
  explicit Bench(ConfigNode root) : root_(std::move(root)) {}
  ConfigNode root_;
  std::string name_;
  std::string file_;
  std::string description_;
  std::optional<std::uint64_t> seed_;
  std::map<std::string, DeviceConfig> devices_;
};

/// Drivers that run on the simulated clock.
bool is_simulated_driver(const std::string& driver);

}  // namespace timerig::config
