#pragma once
// Backends of one device capability, by name. Each backend gives a parse step that reads and checks
// its bench section (keys and values, file:line:key errors) and opens nothing; the parse step
// returns the open step, which opens the device from what was checked. `timerig validate` runs
// only the parse steps; a session runs each device's open step once.
//
// Each capability keeps its list of backends in one place, one line per backend (an explicit list:
// static self-registration would be dropped by the linker from a static library).

#include <algorithm>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/config/bench.hpp"

namespace timerig::config {

template <class Opened, class Context>
struct Backend {
  /// The step that opens the device from the checked section.
  using Opener = std::function<Opened(Context&)>;
  /// Reads and checks `section` (its `bench` for wiring that other sections declare).
  using Parser = std::function<Opener(const DeviceConfig& section, const Bench& bench)>;

  std::string name;
  Parser parse;
  /// What this backend offers beyond the capability itself ("trigger_input" for a camera).
  std::vector<std::string> features = {};
};

template <class Opened, class Context>
class BackendRegistry {
 public:
  using Entry = Backend<Opened, Context>;
  using Opener = typename Entry::Opener;

  /// `capability` names the registry in errors ("camera", "pulse output").
  BackendRegistry(std::string capability, std::vector<Entry> backends)
      : capability_(std::move(capability)), backends_(std::move(backends)) {}

  /// The backend `section.driver` names; fails at the section's `driver` key naming the known ones.
  [[nodiscard]] const Entry& find(const DeviceConfig& section) const {
    for (const auto& b : backends_) {
      if (b.name == section.driver) {
        return b;
      }
    }
    section.node.fail("driver", "one of " + joined(names()) + " (the " + capability_ + " backends)");
  }
  /// Checks `section` and returns the step that opens it.
  [[nodiscard]] Opener parse(const DeviceConfig& section, const Bench& bench) const {
    return find(section).parse(section, bench);
  }
  /// Every backend's name, or those that offer `feature`.
  [[nodiscard]] std::vector<std::string> names(std::string_view feature = {}) const {
    std::vector<std::string> out;
    for (const auto& b : backends_) {
      if (feature.empty() || std::find(b.features.begin(), b.features.end(), feature) != b.features.end()) {
        out.push_back(b.name);
      }
    }
    return out;
  }
  [[nodiscard]] bool offers(const std::string& backend, std::string_view feature) const {
    const auto with = names(feature);
    return std::find(with.begin(), with.end(), backend) != with.end();
  }
  [[nodiscard]] const std::string& capability() const { return capability_; }

  /// "a, b, c", for messages.
  static std::string joined(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) {
      out += (out.empty() ? "" : ", ") + n;
    }
    return out;
  }

 private:
  std::string capability_;
  std::vector<Entry> backends_;
};

}  // namespace timerig::config
