# `timerig pps`: PPS characterization, rig oscillator against GPS, and the sync truth check, in its
# steps (acquire, analyse, record; run() in pps_procedure.cpp takes them in order).
timerig_add_procedure(timerig_pps_procedure
  SOURCES pps_procedure.cpp correlated_mean.cpp acquire.cpp analyse.cpp record.cpp pulse_train.cpp sync_truth_check.cpp
  LINKS timerig_conditions timerig_edges timerig_rig_sync timerig_rig_host)
