# The rig board's tests, one folder per source folder: protocol, firmware core, sim rig, host
# driver and links, clock-sync estimators, the firmware under QEMU.
foreach(part protocol firmware sim host sync qemu)
  add_subdirectory(${part})
endforeach()
