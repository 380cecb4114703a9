# Clock sync with the rig: the procedure behind `timerig sync` and its demo step.
add_library(timerig_proc_clock_sync STATIC clock_sync.cpp)
target_link_libraries(timerig_proc_clock_sync PUBLIC timerig_procedures timerig_rig_host)
set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_proc_clock_sync)
