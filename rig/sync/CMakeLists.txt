# Clock-sync estimators: rig time -> canonical host time from ping-pong exchanges, the baselines they
# are benchmarked against, and a synthetic exchange-trace generator for tests and benchmarks.
add_library(timerig_rig_sync STATIC
  burst_selector.cpp
  delay_filter.cpp
  error_bound.cpp
  exchange_csv.cpp
  exchange_trace.cpp
  lowpass_estimator.cpp
  make_estimator.cpp
  min_rtt_regression.cpp
  px4_estimator.cpp
  robust_estimator.cpp
  trace_replay.cpp
  weighted_line_fit.cpp
)
target_link_libraries(timerig_rig_sync PUBLIC timerig_core)
