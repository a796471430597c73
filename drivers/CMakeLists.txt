# The CANopen layer, one target per folder, each on the one below: afsd_can (can/), afsd_canopen
# (canopen/), afsd_ds402 (ds402/), afsd_asda_a2 (asda_a2/). It links neither the configuration
# nor the models.
add_subdirectory(can)
add_subdirectory(canopen)
add_subdirectory(ds402)
add_subdirectory(asda_a2)

# afsd_sim_drives: the simulated drives (sim/; the simulated screw takes its load from
# models/feeder) and from_config, which maps the loaded configuration onto the driver settings.
add_library(afsd_sim_drives
  sim/sim_drive.cpp
  sim/sim_rig.cpp
  sim/sim_control.cpp
  from_config.cpp
)
target_link_libraries(afsd_sim_drives PUBLIC afsd_asda_a2 afsd_models afsd_config)
