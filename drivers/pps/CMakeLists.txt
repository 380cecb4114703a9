# PPS inputs: RFC 2783 /dev/ppsN and the mock GPS receiver.
add_library(timerig_pps STATIC
  mock_gps.cpp
  rfc2783_source.cpp
)
target_link_libraries(timerig_pps PUBLIC timerig_core timerig_edges)
