# afsd_ds402: the CiA 402 drive profile (state machine, modes, the drive driver on the master).
add_library(afsd_ds402
  cia402.cpp
  cia402_drive.cpp
)
target_link_libraries(afsd_ds402 PUBLIC afsd_canopen)
