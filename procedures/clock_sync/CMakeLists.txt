# Clock sync with the rig: the procedure behind `timerig sync` and its demo step, in its steps
# (acquire, analyse, record; run() in clock_sync.cpp takes them in order).
timerig_add_procedure(timerig_proc_clock_sync SOURCES clock_sync.cpp acquire.cpp analyse.cpp record.cpp
                      LINKS timerig_conditions timerig_rig_host timerig_rig_sync)
