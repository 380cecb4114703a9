// Models patched in place: the motor plugins of a PX4-shaped SDF model get the commissioned time
// constants and nothing else changes; what cannot be matched is a clear error.

#include <tinyxml2.h>
#include <catch2/catch.hpp>

#include <sstream>

#include "calibration/sdf_patch.hpp"
#include "core/errors.hpp"
#include "tests/calibration/sdf_models.hpp"

using namespace timerig;
using namespace timerig::calibration;

namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    out.push_back(line);
  }
  return out;
}

/// The document as a flat list of what it holds (node kinds, names, attributes in order, texts,
/// comments), with the text of the time-constant elements left out: two models that differ only
/// there give the same list, whatever their formatting.
void flatten(const tinyxml2::XMLNode* node, std::vector<std::string>& out) {
  for (const auto* n = node->FirstChild(); n != nullptr; n = n->NextSibling()) {
    if (const auto* e = n->ToElement()) {
      std::string tag = std::string("<") + e->Name();
      for (const auto* a = e->FirstAttribute(); a != nullptr; a = a->Next()) {
        tag += std::string(" ") + a->Name() + "=" + a->Value();
      }
      out.push_back(tag);
      const std::string name = e->Name();
      if (name != "timeConstantUp" && name != "timeConstantDown") {
        flatten(e, out);
      }
      out.push_back("</" + name);
    } else if (const auto* c = n->ToComment()) {
      out.push_back(std::string("comment ") + c->Value());
    } else if (const auto* t = n->ToText()) {
      out.push_back(std::string("text ") + t->Value());
    } else if (const auto* d = n->ToDeclaration()) {
      out.push_back(std::string("declaration ") + d->Value());
    }
  }
}

std::vector<std::string> flat(const std::string& text) {
  tinyxml2::XMLDocument doc(true, tinyxml2::PRESERVE_WHITESPACE);
  REQUIRE(doc.Parse(text.c_str()) == tinyxml2::XML_SUCCESS);
  std::vector<std::string> out;
  flatten(&doc, out);
  return out;
}

}  // namespace

TEST_CASE("a gz-sim model patched in place changes exactly its motors' two time-constant lines") {
  test::TestStore t;
  const auto values = test::commissioned(t, test::quad_mock_motors());
  const std::string in = test::read_text(test::source_path(test::kX500Model));
  const auto patch = patch_sdf_model(in, "model.sdf", values, "quad-mock-0001", SdfFlavor::gz_sim, false);
  const auto a = lines(in);
  const auto b = lines(patch.text);
  REQUIRE(a.size() == b.size());
  std::vector<std::string> changed;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i]) {
      changed.push_back(b[i]);
    }
  }
  // Motors 0..3 are front_right, rear_left, front_left, rear_right: 32/55, 35/60, 30/52, 41/70 ms.
  CHECK(changed ==
        std::vector<std::string>{
            "      <timeConstantUp>0.032</timeConstantUp>", "      <timeConstantDown>0.055</timeConstantDown>",
            "      <timeConstantUp>0.035</timeConstantUp>", "      <timeConstantDown>0.06</timeConstantDown>",
            "      <timeConstantUp>0.03</timeConstantUp>", "      <timeConstantDown>0.052</timeConstantDown>",
            "      <timeConstantUp>0.041</timeConstantUp>", "      <timeConstantDown>0.07</timeConstantDown>"});
  REQUIRE(patch.changes.size() == 4);
  CHECK_THAT(patch.changes[3], Catch::Contains("MOT-A1004") && Catch::Contains("rear_right"));
}

TEST_CASE("a Gazebo Classic model is matched by motorNumber or joint name and stays the same document") {
  test::TestStore t;
  const auto values = test::commissioned(t, test::quad_mock_motors());
  const std::string in = test::read_text(test::source_path(test::kIrisModel));
  const auto patch = patch_sdf_model(in, "iris.sdf", values, "quad-mock-0001", SdfFlavor::gazebo_classic, false);
  // Single-quoted attributes and empty elements come back in tinyxml2's spelling; what the document
  // holds (and its comments, in their places) does not change.
  CHECK(flat(patch.text) == flat(in));
  CHECK(patch.text.find("<!-- no motorNumber here: matched by its joint name -->") != std::string::npos);
  tinyxml2::XMLDocument doc;
  REQUIRE(doc.Parse(patch.text.c_str()) == tinyxml2::XML_SUCCESS);
  std::map<std::string, double> up;
  for (auto* p = doc.RootElement()->FirstChildElement("model")->FirstChildElement("plugin"); p != nullptr;
       p = p->NextSiblingElement("plugin")) {
    up[p->FirstChildElement("jointName")->GetText()] = p->FirstChildElement("timeConstantUp")->DoubleText();
  }
  CHECK(up ==
        std::map<std::string, double>{
            {"rotor_0_joint", 0.032}, {"rotor_1_joint", 0.035}, {"rotor_2_joint", 0.030}, {"rotor_3_joint", 0.041}});
}

TEST_CASE("a motor without a commissioned unit, or a unit without a motor, is an error unless partial") {
  test::TestStore t;
  auto three = test::quad_mock_motors();
  three.pop_back();  // rear_right (motor 3) not commissioned
  const auto values = test::commissioned(t, three);
  const std::string in = test::read_text(test::source_path(test::kX500Model));
  CHECK_THROWS_WITH(patch_sdf_model(in, "model.sdf", values, "quad-mock-0001", SdfFlavor::gz_sim, false),
                    Catch::Contains("model.sdf:") &&
                        Catch::Contains("motor 3 (rotor_3_joint) has no commissioned unit") &&
                        Catch::Contains("--allow-partial"));
  const auto partial = patch_sdf_model(in, "model.sdf", values, "quad-mock-0001", SdfFlavor::gz_sim, true);
  CHECK(partial.text.find("<timeConstantUp>0.0125</timeConstantUp>") != std::string::npos);  // motor 3 kept
  CHECK(partial.text.find("<timeConstantUp>0.032</timeConstantUp>") != std::string::npos);

  // A model with three motor plugins for four units.
  test::TestStore t4;
  const auto four = test::commissioned(t4, test::quad_mock_motors());
  tinyxml2::XMLDocument doc;
  REQUIRE(doc.Parse(in.c_str()) == tinyxml2::XML_SUCCESS);
  auto* model = doc.RootElement()->FirstChildElement("model");
  tinyxml2::XMLElement* last = nullptr;
  for (auto* p = model->FirstChildElement("plugin"); p != nullptr; p = p->NextSiblingElement("plugin")) {
    last = p;
  }
  model->DeleteChild(last);
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  CHECK_THROWS_WITH(patch_sdf_model(printer.CStr(), "three.sdf", four, "quad-mock-0001", SdfFlavor::gz_sim, false),
                    Catch::Contains("unit MOT-A1004") && Catch::Contains("has no motor plugin in the model"));
}

TEST_CASE("a model that is not what the export expects is refused with file and line") {
  test::TestStore t;
  const auto values = test::commissioned(t, test::quad_mock_motors());
  CHECK_THROWS_WITH(patch_sdf_model("<sdf><model>\n<plugin></model></sdf>", "broken.sdf", values, "quad-mock-0001",
                                    SdfFlavor::gz_sim, false),
                    Catch::StartsWith("broken.sdf:2: not an XML model"));
  const std::string iris = test::read_text(test::source_path(test::kIrisModel));
  CHECK_THROWS_WITH(patch_sdf_model(iris, "iris.sdf", values, "quad-mock-0001", SdfFlavor::gz_sim, false),
                    Catch::Contains("no gz::sim::systems::MulticopterMotorModel plugin") &&
                        Catch::Contains("use --format gazebo-classic"));
  const std::string nameless =
      "<sdf version=\"1.9\"><model name=\"m\">\n<plugin filename=\"gz-sim-multicopter-motor-model-system\" "
      "name=\"gz::sim::systems::MulticopterMotorModel\"><jointName>prop</jointName></plugin></model></sdf>";
  CHECK_THROWS_WITH(
      patch_sdf_model(nameless, "m.sdf", values, "quad-mock-0001", SdfFlavor::gz_sim, false),
      Catch::StartsWith("m.sdf:2: plugin: a gz::sim::systems::MulticopterMotorModel without <motorNumber>"));
  std::string twice = test::read_text(test::source_path(test::kX500Model));
  const auto second = twice.find("<motorNumber>1</motorNumber>");
  REQUIRE(second != std::string::npos);
  twice.replace(second, 27, "<motorNumber>0</motorNumber>");
  CHECK_THROWS_WITH(patch_sdf_model(twice, "model.sdf", values, "quad-mock-0001", SdfFlavor::gz_sim, false),
                    Catch::Contains("motor 0 again"));
  CHECK_THROWS_WITH(patch_sdf_model(iris, "iris.sdf", values, "no-such-airframe", SdfFlavor::gazebo_classic, false),
                    Catch::Contains("unknown airframe 'no-such-airframe'"));
}
