# Edges on timing lines (PPS, photodiodes, strobes), whoever stamps them: the edge type and the
# EdgeSource interface every stamper implements, the canonical-clock view of any source, and the
# simulated stamper of a wire of the simulated world.
add_library(timerig_edges STATIC
  sim_edge_source.cpp
)
target_link_libraries(timerig_edges PUBLIC timerig_core)
