#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/errors.hpp"
#include "reports/csv_export.hpp"
#include "reports/html.hpp"
#include "reports/record_report.hpp"
#include "reports/svg_plot.hpp"
#include "tests/support/paths.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace timerig;
using namespace timerig::reports;

namespace {
nlohmann::json sample() { return load_record(test::source_path("tests/reports/data/all-plot-kinds.json")); }
std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) {
    ++n;
  }
  return n;
}
}  // namespace

TEST_CASE("a record page holds a plot per view, the tables and the provenance") {
  const auto html = render_record_html(sample());
  for (const char* id : {"plot-latency-hist", "plot-offset-vs-truth", "plot-residuals", "plot-exposure-timing"}) {
    CHECK_THAT(html, Catch::Contains(std::string("id=\"") + id + "\""));
  }
  CHECK(count(html, "<svg ") == 4);
  // Markers of the histogram, the band of the line plot, the lanes of the timing diagram.
  CHECK_THAT(html, Catch::Contains("p99.9 = 3.7"));
  CHECK(count(html, "class=\"band\"") == 1);
  CHECK_THAT(html, Catch::Contains("row 479 exposure"));
  CHECK_THAT(html, Catch::Contains("<tr class=\"fail\"><td>latency_p99"));
  CHECK_THAT(html, Catch::Contains("<tr class=\"marginal\"><td>drift"));
  CHECK_THAT(html, Catch::Contains("SIM-RIG-0001"));
  CHECK_THAT(html, Catch::Contains("backend: camera"));
  // Notes are text, never markup; nothing is fetched at view time.
  CHECK_THAT(html, Catch::Contains("&lt;with markup &amp; quotes &quot;&gt;"));
  CHECK_THAT(html, !Catch::Contains("<script") && !Catch::Contains("http://") && !Catch::Contains("https://") &&
                       !Catch::Contains("@import"));
}

TEST_CASE("the CSV beside the page holds every plotted point") {
  const auto j = sample();
  const auto csv = plots_csv(j["raw"]["plots"]);
  std::size_t points = 0;
  for (const auto& p : j["raw"]["plots"]) {
    for (const auto& s : p["series"]) {
      points += s["x"].size();
    }
  }
  CHECK(count(csv, "\n") == points + 1);
  CHECK_THAT(csv, Catch::StartsWith("plot_id,series,index,x,y,lower,upper\n"));
  CHECK_THAT(csv, Catch::Contains("offset-vs-truth,estimate,0,0,"));
  CHECK(csv_field("a,b\"c") == "\"a,b\"\"c\"");

  const auto dir = test::scratch_dir("report-test");
  const auto files = write_record_report(j, dir.string(), "plot-kinds-0f6e3a1c");
  CHECK(std::filesystem::exists(files.html));
  CHECK(std::filesystem::file_size(files.csv) == csv.size());
  std::ifstream in(files.html);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THAT(html, Catch::Contains("href=\"plot-kinds-0f6e3a1c.csv\""));
  std::filesystem::remove_all(dir);
}

TEST_CASE("a malformed plot view is reported in its place and the rest still renders") {
  auto j = sample();
  j["raw"]["plots"][1]["series"][0]["y"].erase(0);
  CHECK_THROWS_AS(render_plot_svg(j["raw"]["plots"][1]), BadInput);
  j["raw"]["plots"][2]["kind"] = "pie";
  const auto html = render_record_html(j);
  CHECK_THAT(html, Catch::Contains("raw.plots[1]") && Catch::Contains("but &#39;y&#39; has 119"));
  CHECK_THAT(html, Catch::Contains("raw.plots[2]") && Catch::Contains("pie"));
  CHECK(count(html, "<svg ") == 2);
}

TEST_CASE("calibration values that recur across records get a history plot") {
  auto a = sample();
  auto b = sample();
  b["started_utc"] = "2026-01-03T00:00:00.000Z";
  b["results"]["calibration"][0]["value"] = 23.4;
  const auto plots = history_plots({b, a});
  REQUIRE(plots.size() == 1);
  const auto& s = plots[0]["series"][0];
  CHECK(s["x"] == nlohmann::json::array({0.0, 2.0}));  // sorted by time, in days
  CHECK(s["y"] == nlohmann::json::array({23.02, 23.4}));
  CHECK(s["upper"][1].get<double>() == Approx(23.45));
  CHECK(history_plots({a}).empty());
  // Records that all started at one instant (simulated ones share an epoch) are told apart by their
  // order, not drawn on an axis of no span.
  auto c = sample();
  c["results"]["calibration"][0]["value"] = 23.1;
  const auto same_time = history_plots({a, c});
  REQUIRE(same_time.size() == 1);
  CHECK(same_time[0]["series"][0]["x"] == nlohmann::json::array({1.0, 2.0}));
  CHECK_THAT(same_time[0]["x_label"].get<std::string>(), Catch::Contains("record"));
  CHECK_THAT(render_plot_svg(plots[0]), Catch::Contains("id=\"plot-history-SIM-RIG-0001-oscillator_ppm\""));
  // A value stored without an uncertainty: no band, rather than one pinched to zero at that value.
  c["results"]["calibration"][0].erase("uncertainty");
  const auto unbanded = history_plots({a, c})[0]["series"][0];
  CHECK_FALSE(unbanded.contains("upper"));
  CHECK(unbanded["label"] == "oscillator_ppm");
}
