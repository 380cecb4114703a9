// The store's contract, run unchanged against SQLite and against a real PostgreSQL server.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <map>
#include <random>
#include <thread>

#include "calibration/store.hpp"
#include "core/errors.hpp"
#include "tests/calibration/record_builder.hpp"
#include "tests/calibration/store_fixture.hpp"

using namespace timerig;
using namespace timerig::calibration;
using timerig::test::TestStore;

namespace {

constexpr const char* kJan = "2026-01-10T09:00:00.000Z";
constexpr const char* kFeb = "2026-02-10T09:00:00.000Z";
constexpr const char* kMar = "2026-03-10T09:00:00.000Z";

std::vector<test::MotorTruth> scaled(std::vector<test::MotorTruth> motors, const std::string& serial,
                                     double up_factor) {
  for (auto& m : motors) {
    if (m.serial == serial) {
      m.tau_up_ms *= up_factor;
    }
  }
  return motors;
}

const StoredValue& latest(const UnitCalibration& c, const std::string& quantity) {
  for (const auto& s : c.latest) {
    if (s.value.quantity == quantity) {
      return s;
    }
  }
  FAIL("no " << quantity);
  throw;
}

/// Waits for a child and returns its exit status (or 128 + signal).
int wait_child(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

TEST_CASE("an imported record's values are the latest calibration, with their provenance") {
  TestStore t;
  auto store = open_store(t.url());
  CHECK(store->backend() == (TestStore::postgres() ? "postgresql" : "sqlite"));
  CHECK(store->schema_version() == kSchemaVersion);
  const auto record = test::motor_record(kJan, test::quad_mock_motors());
  const auto result = store->import_record(record);
  CHECK(result.record_id == record["record_id"]);
  CHECK(result.procedure == "motor_step");
  CHECK(result.values_stored == 8);
  CHECK(result.keys == std::vector<std::string>{"MOT-A1001", "MOT-A1002", "MOT-A1003", "MOT-A1004"});
  REQUIRE(result.superseded.size() == 8);
  CHECK_FALSE(result.superseded[0].previous.has_value());

  const auto c = store->show("MOT-A1004");
  CHECK(c.unit.kind == "actuator_unit");
  CHECK(c.unit.model == "mot-2207-1750kv");
  CHECK(c.unit.airframe == "quad-mock-0001");
  CHECK(c.unit.position == "rear_right");
  CHECK(c.unit.esc_node_id == 14);
  const auto& up = latest(c, "tau_up_ms");
  CHECK(up.value.value == 41.0);
  CHECK(up.value.unit == "ms");
  CHECK(up.value.uncertainty == 0.4);
  CHECK(up.value.ci95_low == Approx(40.2));
  CHECK(up.provenance.record_id == record["record_id"]);
  CHECK(up.provenance.bench == "mock-bench");
  CHECK(up.provenance.rig_serial == "SIM-RIG-0001");
  CHECK(up.provenance.rig_firmware == "0.1.0");
  CHECK(up.provenance.software_version == "0.1.0-test");
  CHECK(up.provenance.conditions == "cold");
  CHECK(up.provenance.simulated);
  CHECK(up.provenance.started_utc == kJan);
  CHECK(up.provenance.imported_utc.size() == std::string("2026-01-01T00:00:00.000Z").size());
  CHECK(store->record_json(result.record_id) == record);

  store->import_record(test::camera_record(kJan, "imx296-global", 8200.0, 41000.0));
  const auto units = store->units();
  REQUIRE(units.size() == 5);
  CHECK(std::count_if(units.begin(), units.end(), [](const UnitSummary& u) { return u.kind == "sensor_model"; }) == 1);
  CHECK(latest(store->show("imx296-global"), "stamp_to_measure_us").value.value == 8200.0);
}

TEST_CASE("a new commissioning supersedes the previous one and the history keeps both") {
  TestStore t;
  auto store = open_store(t.url());
  const auto first = test::motor_record(kJan, test::quad_mock_motors());
  store->import_record(first);
  const auto second = test::motor_record(kFeb, scaled(test::quad_mock_motors(), "MOT-A1002", 1.1));
  const auto result = store->import_record(second);
  const auto& s = result.superseded;
  const auto a1002 =
      std::find_if(s.begin(), s.end(), [](const auto& x) { return x.key == "MOT-A1002" && x.quantity == "tau_up_ms"; });
  REQUIRE(a1002 != s.end());
  CHECK(a1002->previous == 35.0);
  CHECK(a1002->previous_record_id == first["record_id"]);
  CHECK(a1002->value == Approx(38.5));

  CHECK(latest(store->show("MOT-A1002"), "tau_up_ms").value.value == Approx(38.5));
  CHECK(store->value_count() == 16);  // nothing replaced in place
  const auto history = store->history("MOT-A1002");
  REQUIRE(history.size() == 2);
  CHECK(history[0].provenance.record_id == first["record_id"]);
  CHECK_FALSE(history[0].values[0].previous.has_value());
  const auto& change = history[1].values[0];
  CHECK(change.value.quantity == "tau_up_ms");
  CHECK(change.previous == 35.0);
  CHECK(*change.delta == Approx(3.5));
  CHECK(*change.relative == Approx(0.1));
  CHECK(store->units()[1].commissionings == 2);
}

TEST_CASE("an older record imported late joins the history without becoming the latest") {
  TestStore t;
  auto store = open_store(t.url());
  store->import_record(test::motor_record(kMar, test::quad_mock_motors()));
  const auto late = store->import_record(test::motor_record(kJan, scaled(test::quad_mock_motors(), "MOT-A1001", 2.0)));
  CHECK(late.superseded.empty());
  CHECK(latest(store->show("MOT-A1001"), "tau_up_ms").value.value == 32.0);
  const auto history = store->history("MOT-A1001");
  REQUIRE(history.size() == 2);
  CHECK(history[0].provenance.started_utc == kJan);
  CHECK(history[0].values[0].value.value == 64.0);
}

TEST_CASE("drift flags a unit that moved from its previous value or from its model's population") {
  TestStore t;
  auto store = open_store(t.url());
  store->import_record(test::motor_record(kJan, test::quad_mock_motors()));
  CHECK(store->drift({}).empty());  // real unit-to-unit spread (up to 28 %) is not drift
  // MOT-A1003 +5 % (within tolerance), MOT-A1004 +35 %.
  auto motors = scaled(scaled(test::quad_mock_motors(), "MOT-A1003", 1.05), "MOT-A1004", 1.35);
  store->import_record(test::motor_record(kFeb, motors));
  const auto flags = store->drift({});
  REQUIRE(flags.size() == 2);
  for (const auto& f : flags) {
    CHECK(f.key == "MOT-A1004");
    CHECK(f.quantity == "tau_up_ms");
    CHECK(f.value == Approx(41 * 1.35));
  }
  const auto previous = std::find_if(flags.begin(), flags.end(), [](const auto& f) { return f.against == "previous"; });
  REQUIRE(previous != flags.end());
  CHECK(previous->reference == 41.0);
  CHECK(previous->relative == Approx(0.35));
  CHECK(*previous->sigmas == Approx(41 * 0.35 / std::hypot(0.4, 0.4)));
  const auto population =
      std::find_if(flags.begin(), flags.end(), [](const auto& f) { return f.against == "population"; });
  REQUIRE(population != flags.end());
  CHECK(population->reference == Approx(32.0));  // median of 32, 35, 31.5
  // A tighter tolerance catches the 5 % change too; a looser one nothing.
  CHECK(store->drift({0.04, 0.30, 3}).size() == 3);
  CHECK(store->drift({0.5, 2.0, 3}).empty());
  CHECK_THROWS_AS(store->drift({0.0, 0.3, 3}), BadInput);
}

TEST_CASE("a unit's population is the model's other units: with an even count, the mean of the middle two") {
  TestStore t;
  auto store = open_store(t.url());
  // Five units of one model, their tau_up 30, 31, 40, 32, 33 ms: the one at 40 has 30, 31, 32, 33
  // to compare against (median 31.5, +27 %); every other unit has four neighbours including 40.
  auto motors = test::quad_mock_motors();
  motors.push_back({"MOT-A1005", "rear", 5, 0, 0});
  const double taus[] = {30, 31, 40, 32, 33};
  for (std::size_t i = 0; i < motors.size(); ++i) {
    motors[i].tau_up_ms = taus[i];
    motors[i].tau_down_ms = 50;
  }
  store->import_record(test::motor_record(kJan, motors));
  const auto flags = store->drift({0.5, 0.2, 3});
  REQUIRE(flags.size() == 1);
  CHECK(flags[0].key == motors[2].serial);
  CHECK(flags[0].against == "population");
  CHECK(flags[0].reference == Approx(31.5));
  CHECK(flags[0].relative == Approx(40.0 / 31.5 - 1.0));
  // A tolerance of 4.7 % flags the ends too, each against its own others: 30 against {31, 32, 33,
  // 40} (median 32.5, -7.7 %), 33 against {30, 31, 32, 40} (median 31.5, +4.8 %).
  const auto tight = store->drift({0.5, 0.047, 3});
  std::map<std::string, double> reference;
  for (const auto& f : tight) {
    reference[f.key] = f.reference;
  }
  CHECK(reference.at(motors[0].serial) == Approx(32.5));
  CHECK(reference.at(motors[4].serial) == Approx(31.5));
  CHECK(reference.at(motors[2].serial) == Approx(31.5));
  CHECK(reference.count(motors[1].serial) == 0);  // 31 against a median of 32.5: -4.6 %
  CHECK(reference.count(motors[3].serial) == 0);  // 32 against a median of 32: 0 %
}

TEST_CASE("a duplicate import is refused and changes nothing") {
  TestStore t;
  auto store = open_store(t.url());
  const auto record = test::motor_record(kJan, test::quad_mock_motors());
  store->import_record(record);
  CHECK_THROWS_WITH(store->import_record(record), Catch::Contains("already imported"));
  auto changed = record;
  changed["results"]["calibration"][0]["value"] = 99.0;  // same record id, other content
  CHECK_THROWS_AS(store->import_record(changed), BadInput);
  CHECK(store->record_count() == 1);
  CHECK(store->value_count() == 8);
  CHECK(latest(store->show("MOT-A1001"), "tau_up_ms").value.value == 32.0);
}

TEST_CASE("records that fail the checks are refused with the path and change nothing") {
  TestStore t;
  auto store = open_store(t.url());
  store->import_record(test::motor_record(kJan, test::quad_mock_motors()));
  const auto good = test::motor_record(kFeb, test::quad_mock_motors());
  struct Case {
    const char* what;
    std::function<void(nlohmann::json&)> spoil;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"not an object", [](auto& j) { j = nlohmann::json::array(); }, "(root)"},
      {"newer record schema", [](auto& j) { j["schema_version"] = 2; }, "schema_version"},
      {"record id not a UUID v4", [](auto& j) { j["record_id"] = "run-42"; }, "record_id"},
      {"no procedure", [](auto& j) { j.erase("procedure"); }, "procedure: got nothing"},
      {"unknown conditions", [](auto& j) { j["conditions"] = "tepid"; }, "conditions"},
      {"calibration not a list",
       [](auto& j) {
         j["results"]["calibration"] = {{"a", 1}};
       },
       "results/calibration"},
      {"value without quantity", [](auto& j) { j["results"]["calibration"][3].erase("quantity"); },
       "results/calibration/3/quantity"},
      {"value not a number", [](auto& j) { j["results"]["calibration"][2]["value"] = "fast"; },
       "results/calibration/2/value: got \"fast\""},
      {"unknown kind", [](auto& j) { j["results"]["calibration"][0]["kind"] = "airframe_unit"; }, "kind"},
      {"negative uncertainty", [](auto& j) { j["results"]["calibration"][1]["uncertainty"] = -0.1; }, "uncertainty"},
      {"inverted interval", [](auto& j) { j["results"]["calibration"][1]["ci95_low"] = 99.0; }, "ci95_low"},
      {"actuator without airframe", [](auto& j) { j["results"]["calibration"][4].erase("airframe"); }, "airframe"},
      {"a quantity twice", [](auto& j) { j["results"]["calibration"][1]["quantity"] = "tau_up_ms"; },
       "one value of 'tau_up_ms'"},
      // Passes the checks, fails on the last value after the others were written: the rollback.
      {"unit stored as another kind",
       [](auto& j) {
         auto& v = j["results"]["calibration"][7];
         v["kind"] = "rig_unit";
       },
       "is stored as a actuator_unit"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    auto j = good;
    c.spoil(j);
    CHECK_THROWS_WITH(store->import_record(j), Catch::Contains(c.message));
    CHECK(store->record_count() == 1);
    CHECK(store->value_count() == 8);
  }
  CHECK(store->units().size() == 4);
  CHECK(store->history("MOT-A1004").size() == 1);
}

TEST_CASE("unknown units are refused with the known ones named") {
  TestStore t;
  auto store = open_store(t.url());
  CHECK_THROWS_WITH(store->show("MOT-A1001"), Catch::Contains("unknown unit") && Catch::Contains("store is empty"));
  store->import_record(test::motor_record(kJan, test::quad_mock_motors()));
  CHECK_THROWS_AS(store->show("MOT-B9999"), BadInput);
  CHECK_THROWS_WITH(store->history("MOT-B9999"), Catch::Contains("MOT-A1003"));
  CHECK_THROWS_AS(store->record_json("00000000-0000-4000-8000-000000000000"), BadInput);
}

TEST_CASE("the stored rows cannot be updated or deleted") {
  TestStore t;
  open_store(t.url())->import_record(test::motor_record(kJan, test::quad_mock_motors()));
  CHECK_THAT(t.raw("UPDATE calibration_values SET value = 1"), Catch::Contains("append-only"));
  CHECK_THAT(t.raw("DELETE FROM records"), Catch::Contains("append-only"));
  CHECK_THAT(t.raw("DELETE FROM schema_migrations"), Catch::Contains("append-only"));
  std::string count;
  CHECK(t.raw("SELECT COUNT(*) FROM calibration_values WHERE value = 1", &count).empty());
  CHECK(count == "0");
}

TEST_CASE("migrations run once and a newer schema is refused") {
  TestStore t;
  open_store(t.url())->import_record(test::motor_record(kJan, test::quad_mock_motors()));
  auto again = open_store(t.url());
  CHECK(again->schema_version() == kSchemaVersion);
  std::string applied;
  CHECK(t.raw("SELECT COUNT(*) FROM schema_migrations", &applied).empty());
  CHECK(applied == std::to_string(kSchemaVersion));  // each migration once
  again.reset();
  CHECK(t.raw("INSERT INTO schema_migrations (version, description, applied_utc) VALUES (99, 'future', 'later')")
            .empty());
  CHECK_THROWS_WITH(open_store(t.url()), Catch::Contains("schema version 99") && Catch::Contains("upgrade timerig"));
  std::string records;
  CHECK(t.raw("SELECT COUNT(*) FROM records", &records).empty());
  CHECK(records == "1");
}

TEST_CASE("two processes writing at once both succeed") {
  TestStore t;
  open_store(t.url());  // created once, so that the writers race on data, not on the first migration
  constexpr int kPerWriter = 12;
  int go[2];
  REQUIRE(::pipe(go) == 0);
  std::vector<pid_t> writers;
  for (int w = 0; w < 2; ++w) {
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ::close(go[1]);
      char byte = 0;
      int code = 0;
      try {
        auto store = open_store(t.url());
        if (::read(go[0], &byte, 1) != 1) {
          std::_Exit(3);
        }
        for (int i = 0; i < kPerWriter; ++i) {
          store->import_record(test::motor_record(fmt::format("2026-0{}-{:02}T00:00:00.000Z", w + 1, i + 1),
                                                  test::quad_mock_motors(), fmt::format("quad-{}", w)));
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "writer %d: %s\n", w, e.what());
        code = 1;
      }
      std::_Exit(code);
    }
    writers.push_back(pid);
  }
  ::close(go[0]);
  const char start[2] = {'g', 'g'};
  REQUIRE(::write(go[1], start, 2) == 2);  // both at once
  ::close(go[1]);
  for (const pid_t pid : writers) {
    CHECK(wait_child(pid) == 0);
  }
  auto store = open_store(t.url());
  CHECK(store->record_count() == 2 * kPerWriter);
  CHECK(store->value_count() == 2 * kPerWriter * 8);
  CHECK(store->history("MOT-A1001").size() == 2 * kPerWriter);
}

TEST_CASE("a process killed in the middle of an import leaves the store consistent") {
  TestStore t;
  const auto committed = test::motor_record(kJan, test::quad_mock_motors());
  const auto killed = test::motor_record(kFeb, test::quad_mock_motors());
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(ready[0]);
    try {
      auto store = open_store(t.url());
      store->import_record(committed);
      // Every row of the second record is written; the commit is not.
      store->import_record(killed, [&] {
        const char byte = 'k';
        if (::write(ready[1], &byte, 1) == 1) {
          ::pause();
        }
      });
    } catch (...) {
    }
    std::_Exit(2);
  }
  ::close(ready[1]);
  char byte = 0;
  REQUIRE(::read(ready[0], &byte, 1) == 1);
  ::kill(pid, SIGKILL);
  CHECK(wait_child(pid) == 128 + SIGKILL);
  ::close(ready[0]);

  if (!TestStore::postgres()) {
    std::string check;
    CHECK(t.raw("PRAGMA integrity_check", &check).empty());
    CHECK(check == "ok");
  }
  auto store = open_store(t.url());
  CHECK(store->record_count() == 1);
  CHECK(store->value_count() == 8);
  // Nothing of the killed import survived, so it imports cleanly now.
  CHECK(store->import_record(killed).values_stored == 8);
  CHECK(store->value_count() == 16);
}

TEST_CASE("kills at random moments of a stream of imports never leave half a record") {
  TestStore t;
  open_store(t.url());
  std::mt19937 rng(20261212);  // fixed: the same kill moments on every run
  std::uniform_int_distribution<int> delay_us(0, 30000);
  std::size_t imported_before = 0;
  for (int round = 0; round < 4; ++round) {
    int progress[2];
    REQUIRE(::pipe(progress) == 0);
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ::close(progress[0]);
      try {
        auto store = open_store(t.url());
        for (int i = 0;; ++i) {
          store->import_record(test::motor_record(fmt::format("2026-0{}-01T00:00:{:02}.000Z", round + 1, i % 60),
                                                  test::quad_mock_motors()));
          const char byte = 'c';
          (void)!::write(progress[1], &byte, 1);
        }
      } catch (...) {
      }
      std::_Exit(2);
    }
    ::close(progress[1]);
    char byte = 0;
    REQUIRE(::read(progress[0], &byte, 1) == 1);  // at least one commit in this round
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(pid, SIGKILL);
    CHECK(wait_child(pid) == 128 + SIGKILL);
    ::close(progress[0]);
    if (!TestStore::postgres()) {
      std::string check;
      CHECK(t.raw("PRAGMA integrity_check", &check).empty());
      CHECK(check == "ok");
    }
    auto store = open_store(t.url());
    const std::size_t records = store->record_count();
    CHECK(records > imported_before);
    CHECK(store->value_count() == records * 8);  // whole records only
    imported_before = records;
  }
}
