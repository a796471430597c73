# afsd_drivers: CAN (SocketCAN, in-process bus), CANopen master, CiA 402, Delta ASD-A2 profile and
# the simulated drives. Knows CAN and drives; the simulated screw takes its load from models/feeder,
# and from_config maps the loaded configuration onto the driver settings.
add_library(afsd_drivers
  can/can_bus.cpp
  can/socketcan_bus.cpp
  can/in_process_bus.cpp
  canopen/protocol.cpp
  canopen/pdo.cpp
  canopen/master.cpp
  ds402/cia402.cpp
  ds402/cia402_drive.cpp
  asda_a2/asda_a2.cpp
  sim/sim_drive.cpp
  sim/sim_rig.cpp
  sim/sim_control.cpp
  from_config.cpp
)
target_include_directories(afsd_drivers PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(afsd_drivers PUBLIC afsd_models afsd_config Threads::Threads)
