// The patched models as the simulators read them: libsdformat12 loads each without an error and its
// motor plugins carry the commissioned time constants, read the way the plugins read them
// (an element of the plugin's SDF, as a double).

#include <catch2/catch.hpp>
#include <sdf/sdf.hh>

#include <filesystem>
#include <fstream>
#include <map>

#include "calibration/sdf_patch.hpp"
#include "tests/calibration/sdf_models.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::calibration;

namespace {

struct Loaded {
  std::size_t errors = 0;
  std::string first_error;
  std::map<std::string, std::pair<double, double>> constants;  // jointName -> (up, down)
};

Loaded load(const std::string& text) {
  const auto path = test::scratch_dir("sdf-load") / "model.sdf";
  std::ofstream(path) << text;
  sdf::Root root;
  const sdf::Errors errors = root.Load(path.string());
  Loaded out;
  out.errors = errors.size();
  if (!errors.empty()) {
    out.first_error = errors.front().Message();
    return out;
  }
  const sdf::Model* model = root.Model();
  REQUIRE(model != nullptr);
  for (sdf::ElementPtr p = model->Element()->GetElement("plugin"); p; p = p->GetNextElement("plugin")) {
    out.constants[p->Get<std::string>("jointName")] = {p->Get<double>("timeConstantUp"),
                                                       p->Get<double>("timeConstantDown")};
  }
  return out;
}

void check_model(const char* model_file, SdfFlavor flavor) {
  test::TestStore t;
  const auto motors = test::quad_mock_motors();
  const auto values = test::commissioned(t, motors);
  const std::string in = test::read_text(test::source_path(model_file));
  const auto before = load(in);
  REQUIRE(before.errors == 0);
  const auto patch = patch_sdf_model(in, model_file, values, "quad-mock-0001", flavor, false);
  const auto after = load(patch.text);
  INFO(after.first_error);
  REQUIRE(after.errors == 0);
  REQUIRE(after.constants.size() == 4);
  for (const auto& m : motors) {
    const std::string joint = fmt::format("rotor_{}_joint", test::motor_number(m.position));
    INFO(joint);
    CHECK(before.constants.at(joint) == std::pair{0.0125, 0.025});  // PX4's defaults, for every rotor
    CHECK(after.constants.at(joint).first == Approx(m.tau_up_ms / 1000.0).epsilon(1e-12));
    CHECK(after.constants.at(joint).second == Approx(m.tau_down_ms / 1000.0).epsilon(1e-12));
  }
}

}  // namespace

TEST_CASE("libsdformat12 loads the patched gz-sim model and its plugins read the commissioned constants") {
  check_model(test::kX500Model, SdfFlavor::gz_sim);
}

TEST_CASE("libsdformat12 loads the patched Gazebo Classic model and its plugins read the commissioned constants") {
  check_model(test::kIrisModel, SdfFlavor::gazebo_classic);
}
