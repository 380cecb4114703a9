# The session every procedure runs in.
add_library(timerig_procedures STATIC
  session.cpp
)
target_link_libraries(timerig_procedures PUBLIC timerig_core)
