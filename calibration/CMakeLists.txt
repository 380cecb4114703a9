# The calibration store (SQLite, PostgreSQL), its exports, and the queries behind `timerig db`.
add_library(timerig_calibration STATIC
  exports.cpp
  import_folder.cpp
  migrations.cpp
  open_store.cpp
  postgres_store.cpp
  record_check.cpp
  record_document.cpp
  sdf_patch.cpp
  sqlite_store.cpp
  store.cpp
)
target_link_libraries(timerig_calibration PUBLIC timerig_core nlohmann_json::nlohmann_json fmt::fmt
                      PRIVATE SQLite::SQLite3 PostgreSQL::PostgreSQL PkgConfig::ZSTD tinyxml2::tinyxml2)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_calibration)
