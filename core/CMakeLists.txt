add_library(timerig_core STATIC
  config/airframe.cpp
  config/bench.cpp
  config/config_error.cpp
  config/config_node.cpp
  device/access_hint.cpp
  progress/progress.cpp
  record/record.cpp
  runtime/io_pumps.cpp
  runtime/runtime.cpp
  sim/event_scheduler.cpp
  sim/oscillator.cpp
  sim/sim_line.cpp
  stats/distribution.cpp
  stats/latency_histogram.cpp
  stats/normal_quantile.cpp
  time/realtime_stamps.cpp
)
target_link_libraries(timerig_core PUBLIC yaml-cpp::yaml-cpp nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog Threads::Threads)
