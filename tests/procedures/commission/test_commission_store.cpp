#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "calibration/store.hpp"
#include "procedures/commission/commission.hpp"
#include "tests/procedures/commission/commission_fixtures.hpp"

using namespace timerig;
using namespace timerig::test;

namespace {
std::string fixture_text() {
  std::ifstream in(source_path("fixtures/airframes/quad-mock.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

record::Record commission_once(const std::string& yaml, std::uint64_t seed, calibration::Store& store) {
  const auto airframe = config::Airframe::parse(config::ConfigNode::from_string(yaml, "quad-mock.yaml"));
  Session session(mock_session(seed));
  auto rec = commission::run_commission(session, airframe);
  commission::store_results(store, rec);
  return rec;
}
}  // namespace

TEST_CASE("commission + store: two commissionings are both in the history, a changed tau is named as drift") {
  const auto dir = std::filesystem::temp_directory_path() / ("timerig-commission-store-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto store = calibration::open_store("sqlite://" + (dir / "cal.sqlite").string());
  const std::string yaml = fixture_text();

  // One seed for every run: simulated records all start on the same simulated epoch, so equal
  // start times leave the store's order to import order (real runs differ by their wall times).
  const auto first = commission_once(yaml, 1, *store);
  const auto second = commission_once(yaml, 1, *store);
  for (const char* serial : {"MOT-A1001", "MOT-A1002", "MOT-A1003", "MOT-A1004"}) {
    const auto history = store->history(serial);
    REQUIRE(history.size() == 2);
    CHECK(history[0].provenance.record_id == first.id());
    CHECK(history[1].provenance.record_id == second.id());
  }
  // Same units, same truth: nothing moved.
  CHECK(second.results()["moved_since_last"].empty());

  // The unit at front_left gets a slower spin-up (tau_up 30 -> 45 ms).
  std::string changed = yaml;
  const std::string before = "tau_up_ms: 30, tau_down_ms: 52";
  REQUIRE(changed.find(before) != std::string::npos);
  changed.replace(changed.find(before), before.size(), "tau_up_ms: 45, tau_down_ms: 52");
  const auto third = commission_once(changed, 1, *store);
  const auto& moved = third.results()["moved_since_last"];
  REQUIRE(moved.size() == 1);
  CHECK(moved[0]["key"] == "MOT-A1003");
  CHECK(moved[0]["quantity"] == "tau_up_ms");
  CHECK(moved[0]["relative"].get<double>() == Approx(0.5).margin(0.03));

  std::vector<std::string> drifted;
  for (const auto& f : store->drift({})) {
    if (f.against == "previous") {
      drifted.push_back(f.key + "/" + f.quantity);
    }
  }
  CHECK(drifted == std::vector<std::string>{"MOT-A1003/tau_up_ms"});
  CHECK(store->history("MOT-A1003").size() == 3);
  std::filesystem::remove_all(dir);
}
