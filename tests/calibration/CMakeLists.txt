# The store suite runs twice: on SQLite, and on a throw-away PostgreSQL server that a ctest fixture
# starts on loopback (its cases exit 77, reported as skipped, when the server binaries are absent).
set(_store_test_libs timerig_calibration timerig_core SQLite::SQLite3 PostgreSQL::PostgreSQL yaml-cpp::yaml-cpp
                      tinyxml2::tinyxml2)

timerig_add_test_suite(calibration_tests
  SOURCES
    test_cli_db.cpp
    test_exports.cpp
    test_procedure_names.cpp
    test_sdf_patch.cpp
    test_sqlite_files.cpp
    test_store_concurrency.cpp
    test_store_contract.cpp
    test_store_documents.cpp
  LIBS ${_store_test_libs}
  LABELS calibration)
# The CLI tests run the built binary.
add_dependencies(calibration_tests timerig)

set(_pg_state ${CMAKE_CURRENT_BINARY_DIR}/postgres)
add_test(NAME "calibration postgres: start" COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/postgres_fixture.sh start ${_pg_state})
add_test(NAME "calibration postgres: stop" COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/postgres_fixture.sh stop ${_pg_state})
set_tests_properties("calibration postgres: start" PROPERTIES FIXTURES_SETUP calibration_postgres LABELS calibration)
set_tests_properties("calibration postgres: stop" PROPERTIES FIXTURES_CLEANUP calibration_postgres LABELS calibration)

timerig_add_test_suite(calibration_postgres_tests
  SOURCES test_store_concurrency.cpp test_store_contract.cpp test_store_documents.cpp
  LIBS ${_store_test_libs}
  LABELS calibration
  PROPERTIES FIXTURES_REQUIRED calibration_postgres SKIP_RETURN_CODE 77)
target_compile_definitions(calibration_postgres_tests PRIVATE TIMERIG_TEST_POSTGRES TIMERIG_PG_STATE_DIR="${_pg_state}")

# The patched SDF models as the simulators load them, through libsdformat12 (Debian libsdformat-dev);
# skipped (77) with the reason when it is not installed.
if(TARGET sdformat12::sdformat12)
  timerig_add_test_suite(calibration_sdformat_tests
    SOURCES test_sdf_load.cpp
    LIBS ${_store_test_libs} sdformat12::sdformat12
    LABELS calibration)
else()
  add_test(NAME "calibration: patched SDF models load in libsdformat12"
           COMMAND sh -c "echo 'skipped: libsdformat12 not installed (Debian libsdformat-dev)'; exit 77")
  set_tests_properties("calibration: patched SDF models load in libsdformat12"
                       PROPERTIES SKIP_RETURN_CODE 77 LABELS calibration)
endif()

# The import benchmark: a ratio against one bare durable SQLite commit, never part of the test run.
add_executable(bench_store_import ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_store_import.cpp)
target_link_libraries(bench_store_import PRIVATE timerig_calibration SQLite::SQLite3)
add_custom_target(run_bench_store_import COMMAND bench_store_import DEPENDS bench_store_import)
add_dependencies(bench run_bench_store_import)

# Many writers on one PostgreSQL (records/s for 1, 2, 4, 8 writers vs one), and the store's size per
# commissioning record and query times at 10,000 records on SQLite and PostgreSQL: benchmarks, on a
# throw-away loopback server of their own (with_postgres.sh), never part of the test run.
set(_bench_pg_state ${CMAKE_CURRENT_BINARY_DIR}/bench-postgres)
add_executable(bench_store_writers ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_store_writers.cpp)
target_link_libraries(bench_store_writers PRIVATE timerig_calibration timerig_core PostgreSQL::PostgreSQL)
add_custom_target(run_bench_store_writers
                  COMMAND bash ${CMAKE_SOURCE_DIR}/tests/benchmarks/with_postgres.sh ${CMAKE_SOURCE_DIR}
                          ${_bench_pg_state}-writers $<TARGET_FILE:bench_store_writers>
                  DEPENDS bench_store_writers)
add_dependencies(bench run_bench_store_writers)
add_executable(bench_store_scale ${CMAKE_SOURCE_DIR}/tests/benchmarks/bench_store_scale.cpp)
target_link_libraries(bench_store_scale PRIVATE timerig_calibration timerig_core SQLite::SQLite3 PostgreSQL::PostgreSQL)
add_custom_target(run_bench_store_scale
                  COMMAND bash ${CMAKE_SOURCE_DIR}/tests/benchmarks/with_postgres.sh ${CMAKE_SOURCE_DIR}
                          ${_bench_pg_state}-scale $<TARGET_FILE:bench_store_scale> $<TARGET_FILE:timerig>
                          ${CMAKE_SOURCE_DIR}
                  DEPENDS bench_store_scale timerig)
add_dependencies(bench run_bench_store_scale)
