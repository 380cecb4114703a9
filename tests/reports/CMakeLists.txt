timerig_add_test_suite(reports_tests
  SOURCES
    test_budget.cpp
    test_budget_db.cpp
    test_record_report.cpp
  LIBS timerig_reports timerig_calibration timerig_camera_latency
  LABELS reports)

# The report pages in headless Chromium: no console errors, the expected SVG plots, and a
# screenshot written into the build tree as a CI artifact. Skipped (77) when chromium is absent.
add_test(NAME "reports: pages render in headless chromium"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/chromium_check.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/artifacts/reports)
set_tests_properties("reports: pages render in headless chromium" PROPERTIES SKIP_RETURN_CODE 77 LABELS reports
                     TIMEOUT 240 RESOURCE_LOCK chromium)

# `timerig db report` (the fleet page and a page per unit) in headless Chromium, same rules.
add_test(NAME "reports: the fleet page renders in headless chromium"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fleet_chromium_check.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/artifacts/fleet)
set_tests_properties("reports: the fleet page renders in headless chromium" PROPERTIES SKIP_RETURN_CODE 77
                     LABELS reports TIMEOUT 240 RESOURCE_LOCK chromium)

# The budget subcommand end to end: text and --json output, exit 1 when the budget does not close
# or the p99 widened past the baseline's tolerance, exit 2 with file:line:key on a bad file.
add_test(NAME "cli: budget"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_budget.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: budget" PROPERTIES LABELS "reports;cli" TIMEOUT 120)

# The benchmark of budget composition (grid convolution vs a Monte Carlo baseline).
add_executable(bench_budget ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_budget.cpp)
target_link_libraries(bench_budget PRIVATE timerig_reports)
add_custom_target(run_bench_budget COMMAND bench_budget DEPENDS bench_budget)
add_dependencies(bench run_bench_budget)

# The same DB stage on PostgreSQL: the calibration suite's throw-away server (its ctest fixture),
# skipped (77) with the reason when the server binaries are absent.
timerig_add_test_suite(reports_postgres_tests
  SOURCES test_budget_db_postgres.cpp
  LIBS timerig_reports timerig_calibration timerig_camera_latency SQLite::SQLite3 PostgreSQL::PostgreSQL
  LABELS reports
  PROPERTIES FIXTURES_REQUIRED calibration_postgres SKIP_RETURN_CODE 77)
target_compile_definitions(reports_postgres_tests PRIVATE TIMERIG_TEST_POSTGRES
                                                          TIMERIG_PG_STATE_DIR="${CMAKE_BINARY_DIR}/tests/calibration/postgres")
