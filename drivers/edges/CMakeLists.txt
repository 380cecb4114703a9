# Edges on timing lines (PPS, photodiodes, strobes), whoever stamps them: the edge type and the
# EdgeSource interface every stamper implements, the canonical-clock view of any source, and the
# simulated stamper of a wire of the simulated world.
add_library(timerig_edges STATIC
  mock/sim_edge_source.cpp
)
target_link_libraries(timerig_edges PUBLIC timerig_core)

# PPS inputs: RFC 2783 /dev/ppsN and the mock GPS receiver.
add_library(timerig_pps STATIC
  mock/mock_gps.cpp
  rfc2783/rfc2783_source.cpp
)
target_link_libraries(timerig_pps PUBLIC timerig_core timerig_edges)
