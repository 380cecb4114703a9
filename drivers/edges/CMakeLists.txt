# Edges on timing lines (PPS, photodiodes, strobes), whoever stamps them. The capability: the edge
# type and the EdgeSource interface every stamper implements, the canonical-clock view of any
# source, quantization reports, the edge-input registry type (timerig_edges). Backends: the mock
# GPS and simulated stamper (mock/), RFC 2783 /dev/ppsN (rfc2783/), a host GPIO line
# (drivers/gpio); timerig_edge_input_backends lists them (edge_input_backends.cpp).
add_library(timerig_edges INTERFACE)
target_link_libraries(timerig_edges INTERFACE timerig_core)

add_library(timerig_edges_mock STATIC mock/sim_edge_source.cpp mock/mock_gps.cpp mock/mock_pps_backend.cpp)
target_link_libraries(timerig_edges_mock PUBLIC timerig_edges)

add_library(timerig_edges_rfc2783 STATIC rfc2783/rfc2783_source.cpp rfc2783/rfc2783_edge_input_backend.cpp)
target_link_libraries(timerig_edges_rfc2783 PUBLIC timerig_edges)

add_library(timerig_edge_input_backends STATIC edge_input_backends.cpp)
target_link_libraries(timerig_edge_input_backends PUBLIC timerig_edges timerig_edges_mock timerig_edges_rfc2783
                                                         timerig_gpio)
