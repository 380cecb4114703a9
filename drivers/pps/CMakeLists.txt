# Edge sources for PPS lines: RFC 2783 /dev/ppsN, simulated observers, and the mock GPS receiver.
add_library(timerig_pps STATIC
  mock_gps.cpp
  rfc2783_source.cpp
  sim_edge_observers.cpp
)
target_link_libraries(timerig_pps PUBLIC timerig_core)
