// SQLite files that are damaged, truncated or not databases at all, store URLs, and the default
// location: refused with a clear error before anything is written, the file left exactly as it was.

#include <stdlib.h>
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "calibration/store.hpp"
#include "core/errors.hpp"
#include "tests/calibration/record_builder.hpp"
#include "tests/calibration/store_fixture.hpp"

using namespace timerig;
using namespace timerig::calibration;

namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

/// A store with enough records to span many pages, closed (so the WAL is checkpointed into the file).
void fill(const std::string& url, int records) {
  auto store = open_store(url);
  for (int i = 0; i < records; ++i) {
    store->import_record(
        test::motor_record(fmt::format("2026-01-{:02}T00:00:00.000Z", i + 1), test::quad_mock_motors()));
  }
}

/// What a bench does with a store: open it and write a record.
void open_and_import(const std::string& url) {
  open_store(url)->import_record(test::motor_record("2026-03-01T00:00:00.000Z", test::quad_mock_motors()));
}

}  // namespace

TEST_CASE("a file that is not a database is refused and left untouched") {
  test::TestStore t;
  std::string garbage(8192, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) {
    garbage[i] = static_cast<char>((i * 7919) % 251);
  }
  write_bytes(t.sqlite_path(), garbage);
  CHECK_THROWS_WITH(open_store(t.url()), Catch::Contains("corrupt or not a timerig store"));
  CHECK(read_bytes(t.sqlite_path()) == garbage);
  CHECK_FALSE(std::filesystem::exists(t.sqlite_path() + "-wal"));
}

TEST_CASE("a truncated database is refused before anything is written and left untouched") {
  test::TestStore t;
  fill(t.url(), 20);
  const std::string whole = read_bytes(t.sqlite_path());
  REQUIRE(whole.size() > 16 * 4096);
  const std::string half = whole.substr(0, whole.size() / 2);
  write_bytes(t.sqlite_path(), half);
  CHECK_THROWS_WITH(open_and_import(t.url()), Catch::Contains("corrupt"));
  CHECK(read_bytes(t.sqlite_path()) == half);
  write_bytes(t.sqlite_path(), whole);  // restored, it opens again with everything
  CHECK(open_store(t.url())->record_count() == 20);
}

TEST_CASE("a database truncated to nothing is refused, not started over") {
  test::TestStore t;
  fill(t.url(), 1);
  write_bytes(t.sqlite_path(), "");
  CHECK_THROWS_WITH(open_store(t.url()), Catch::Contains("empty (truncated?)"));
  CHECK(std::filesystem::file_size(t.sqlite_path()) == 0);
}

TEST_CASE("a damaged page is found by the check before the first write") {
  test::TestStore t;
  fill(t.url(), 20);
  std::string bytes = read_bytes(t.sqlite_path());
  // Overwrite the middle of the file (b-tree pages of records) with a pattern.
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 3 * 4096; ++i) {
    bytes[i] = static_cast<char>(0xA5);
  }
  write_bytes(t.sqlite_path(), bytes);
  CHECK_THROWS_WITH(open_and_import(t.url()), Catch::Contains("corrupt"));
  CHECK(read_bytes(t.sqlite_path()) == bytes);
}

TEST_CASE("a store at the current schema opens for reading while another bench holds the write lock") {
  // The migration on open takes no write transaction when there is nothing to migrate, so a
  // query (db units, history, drift) neither waits for an import in progress nor sees it.
  test::TestStore t;
  fill(t.url(), 3);
  auto writer = open_store(t.url());
  std::size_t seen_by_reader = 0;
  writer->import_record(test::motor_record("2026-02-01T00:00:00.000Z", test::quad_mock_motors()),
                        [&] { seen_by_reader = open_store(t.url())->record_count(); });
  CHECK(seen_by_reader == 3);
  CHECK(open_store(t.url())->record_count() == 4);
}

TEST_CASE("the store file is in WAL mode") {
  test::TestStore t;
  fill(t.url(), 1);
  std::string mode;
  CHECK(t.raw("PRAGMA journal_mode", &mode).empty());
  CHECK(mode == "wal");
}

TEST_CASE("store URLs: a password on argv, unknown schemes and empty paths are refused") {
  CHECK_THROWS_WITH(open_store("postgresql://lab:secret@db.example/timerig"), Catch::Contains("PGPASSWORD"));
  CHECK_THROWS_WITH(open_store("postgres://lab@db.example/timerig?password=secret"), Catch::Contains("~/.pgpass"));
  CHECK_THROWS_WITH(open_store("mysql://lab@db/timerig"), Catch::Contains("expected sqlite:///path/file.sqlite"));
  CHECK_THROWS_AS(open_store("sqlite://"), BadInput);
  CHECK_THROWS_AS(open_store("/tmp/calibration.sqlite"), BadInput);
}

TEST_CASE("a PostgreSQL server that is not there is an I/O error naming the URL") {
  // Port 1 on loopback: nothing listens there.
  CHECK_THROWS_WITH(open_store("postgresql://timerig@127.0.0.1:1/timerig?connect_timeout=2"),
                    Catch::Contains("cannot connect") && Catch::Contains("127.0.0.1:1"));
}

TEST_CASE("the default store lives under XDG_DATA_HOME, else ~/.local/share") {
  const char* old_xdg = std::getenv("XDG_DATA_HOME");
  const std::string saved = old_xdg != nullptr ? old_xdg : "";
  ::setenv("XDG_DATA_HOME", "/srv/data", 1);
  CHECK(default_store_url() == "sqlite:///srv/data/timerig/calibration.sqlite");
  ::setenv("XDG_DATA_HOME", "relative/ignored", 1);  // the XDG spec ignores relative paths
  CHECK(default_store_url() ==
        std::string("sqlite://") + std::getenv("HOME") + "/.local/share/timerig/calibration.sqlite");
  ::unsetenv("XDG_DATA_HOME");
  CHECK(default_store_url() ==
        std::string("sqlite://") + std::getenv("HOME") + "/.local/share/timerig/calibration.sqlite");
  if (old_xdg != nullptr) {
    ::setenv("XDG_DATA_HOME", saved.c_str(), 1);
  }
}
