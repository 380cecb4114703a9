#include "calibration/sdf_patch.hpp"

#include <tinyxml2.h>

#include <charconv>
#include <map>
#include <optional>
#include <regex>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::calibration {

namespace {

using tinyxml2::XMLElement;

/// Indents as the input did (PX4's models use two spaces; tinyxml2 would write four).
class IndentingPrinter : public tinyxml2::XMLPrinter {
 public:
  explicit IndentingPrinter(std::string unit) : unit_(std::move(unit)) {}

 protected:
  void PrintSpace(int depth) override {
    for (int i = 0; i < depth; ++i) {
      Write(unit_.c_str());
    }
  }

 private:
  std::string unit_;
};

/// The whitespace before the first indented element: one level of the file's indentation.
std::string indent_unit(const std::string& text) {
  static const std::regex first_indented(R"(\n([ \t]+)<)");
  std::smatch m;
  return std::regex_search(text, m, first_indented) ? m[1].str() : std::string("  ");
}

bool is_motor_plugin(const XMLElement& plugin, SdfFlavor flavor) {
  const std::string filename = plugin.Attribute("filename") != nullptr ? plugin.Attribute("filename") : "";
  const std::string name = plugin.Attribute("name") != nullptr ? plugin.Attribute("name") : "";
  if (flavor == SdfFlavor::gazebo_classic) {
    return filename.find("gazebo_motor_model") != std::string::npos;
  }
  return name == "gz::sim::systems::MulticopterMotorModel" ||
         name == "ignition::gazebo::systems::MulticopterMotorModel" ||
         filename.find("multicopter-motor-model-system") != std::string::npos;
}

bool is_other_flavor_plugin(const XMLElement& plugin, SdfFlavor flavor) {
  return is_motor_plugin(plugin, flavor == SdfFlavor::gz_sim ? SdfFlavor::gazebo_classic : SdfFlavor::gz_sim);
}

std::string flavor_plugin(SdfFlavor flavor) {
  return flavor == SdfFlavor::gz_sim ? "gz::sim::systems::MulticopterMotorModel" : "libgazebo_motor_model.so";
}

void collect_plugins(XMLElement* element, std::vector<XMLElement*>& plugins) {
  for (XMLElement* child = element->FirstChildElement(); child != nullptr; child = child->NextSiblingElement()) {
    if (std::string_view(child->Name()) == "plugin") {
      plugins.push_back(child);
    } else {
      collect_plugins(child, plugins);
    }
  }
}

std::string child_text(const XMLElement& plugin, const char* name) {
  const XMLElement* e = plugin.FirstChildElement(name);
  return e != nullptr && e->GetText() != nullptr ? std::string(e->GetText()) : std::string();
}

std::optional<int> parse_int(std::string text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  const auto last = text.find_last_not_of(" \t\r\n");
  if (first == std::string::npos) {
    return std::nullopt;
  }
  text = text.substr(first, last - first + 1);
  int n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec != std::errc{} || end != text.data() + text.size()) {
    return std::nullopt;
  }
  return n;
}

struct MotorPlugin {
  XMLElement* element;
  int motor;
  std::string joint;
};

MotorPlugin identify(XMLElement* plugin, SdfFlavor flavor, const std::string& where) {
  const std::string joint = child_text(*plugin, "jointName");
  std::vector<const char*> number_tags = {"motorNumber"};
  if (flavor == SdfFlavor::gz_sim) {
    number_tags.push_back("actuator_number");
  }
  for (const char* tag : number_tags) {
    if (const XMLElement* e = plugin->FirstChildElement(tag)) {
      const auto n = parse_int(e->GetText() != nullptr ? e->GetText() : "");
      if (!n || *n < 0) {
        throw BadInput(fmt::format("{}:{}: plugin/{}: got \"{}\", expected a motor number (0, 1, ...)", where,
                                   e->GetLineNum(), tag, e->GetText() != nullptr ? e->GetText() : ""));
      }
      return {plugin, *n, joint};
    }
  }
  static const std::regex rotor_joint(R"(^\s*rotor_(\d+)_joint\s*$)");
  std::smatch m;
  if (std::regex_match(joint, m, rotor_joint)) {
    return {plugin, std::stoi(m[1].str()), joint};
  }
  throw BadInput(fmt::format("{}:{}: plugin: a {} without <motorNumber>{} or a <jointName> rotor_N_joint (got \"{}\")",
                             where, plugin->GetLineNum(), flavor_plugin(flavor),
                             flavor == SdfFlavor::gz_sim ? ", <actuator_number>" : "", joint));
}

/// Sets (or adds, at the end of the plugin) one element's text.
void set_value(XMLElement& plugin, const char* tag, double seconds) {
  XMLElement* e = plugin.FirstChildElement(tag);
  if (e == nullptr) {
    e = plugin.InsertNewChildElement(tag);
  }
  e->SetText(fmt::format("{}", seconds).c_str());
}

}  // namespace

SdfPatch patch_sdf_model(const std::string& model_text, const std::string& model_file,
                         const std::vector<StoredValue>& values, const std::string& airframe, SdfFlavor flavor,
                         bool allow_partial) {
  const auto units = airframe_rotor_units(values, airframe);
  tinyxml2::XMLDocument doc(true, tinyxml2::PRESERVE_WHITESPACE);
  if (doc.Parse(model_text.data(), model_text.size()) != tinyxml2::XML_SUCCESS) {
    throw BadInput(fmt::format("{}:{}: not an XML model: {}", model_file, doc.ErrorLineNum(), doc.ErrorStr()));
  }
  XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string_view(root->Name()) != "sdf") {
    throw BadInput(
        fmt::format("{}: the root element is <{}>, expected <sdf>", model_file, root != nullptr ? root->Name() : ""));
  }
  std::vector<XMLElement*> plugins;
  collect_plugins(root, plugins);
  std::vector<MotorPlugin> motors;
  std::size_t other_flavor = 0;
  for (XMLElement* p : plugins) {
    if (is_motor_plugin(*p, flavor)) {
      motors.push_back(identify(p, flavor, model_file));
    } else if (is_other_flavor_plugin(*p, flavor)) {
      ++other_flavor;
    }
  }
  if (motors.empty()) {
    throw BadInput(fmt::format(
        "{}: no {} plugin in the model{}", model_file, flavor_plugin(flavor),
        other_flavor == 0
            ? std::string()
            : fmt::format(" ({} {} plugin(s): use --format {})", other_flavor,
                          flavor_plugin(flavor == SdfFlavor::gz_sim ? SdfFlavor::gazebo_classic : SdfFlavor::gz_sim),
                          flavor == SdfFlavor::gz_sim ? "gazebo-classic" : "gz-sim")));
  }
  std::map<int, const MotorPlugin*> by_motor;
  for (const auto& m : motors) {
    if (const auto [it, fresh] = by_motor.emplace(m.motor, &m); !fresh) {
      throw BadInput(fmt::format("{}:{}: plugin: motor {} again (first at line {})", model_file,
                                 m.element->GetLineNum(), m.motor, it->second->element->GetLineNum()));
    }
  }
  std::vector<std::string> unit_motors;
  for (const auto& [n, u] : units) {
    unit_motors.push_back(fmt::format("{} at motor {}", u.serial, n));
  }
  SdfPatch out;
  std::vector<std::string> problems;
  for (const auto& m : motors) {
    const auto unit = units.find(m.motor);
    if (unit == units.end()) {
      problems.push_back(fmt::format(
          "{}:{}: motor {}{} has no commissioned unit in airframe '{}' ({})", model_file, m.element->GetLineNum(),
          m.motor, m.joint.empty() ? std::string() : " (" + m.joint + ")", airframe, fmt::join(unit_motors, ", ")));
      out.changes.push_back(fmt::format("motor {}: no commissioned unit, values kept", m.motor));
      continue;
    }
    const auto& u = unit->second;
    set_value(*m.element, "timeConstantUp", u.tau_up_s);
    set_value(*m.element, "timeConstantDown", u.tau_down_s);
    out.changes.push_back(
        fmt::format("motor {} ({}): unit {} at {}: timeConstantUp {} s (record {}), timeConstantDown {} s (record {})",
                    m.motor, m.joint, u.serial, u.position, u.tau_up_s, u.up_record_id.substr(0, 8), u.tau_down_s,
                    u.down_record_id.substr(0, 8)));
  }
  for (const auto& [n, u] : units) {
    if (by_motor.count(n) == 0) {
      problems.push_back(fmt::format("{}: unit {} of airframe '{}' (at {}, motor {}) has no motor plugin in the model",
                                     model_file, u.serial, airframe, u.position, n));
      out.changes.push_back(fmt::format("unit {} (motor {}): no motor plugin in the model, not exported", u.serial, n));
    }
  }
  if (!problems.empty() && !allow_partial) {
    throw BadInput(fmt::format("{} (--allow-partial writes the model anyway)", fmt::join(problems, "; ")));
  }
  IndentingPrinter printer(indent_unit(model_text));
  doc.Print(&printer);
  out.text = printer.CStr();
  return out;
}

}  // namespace timerig::calibration
