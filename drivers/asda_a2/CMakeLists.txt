# afsd_asda_a2: the Delta ASD-A2's objects, units and alarms on top of CiA 402.
add_library(afsd_asda_a2 asda_a2.cpp)
target_link_libraries(afsd_asda_a2 PUBLIC afsd_ds402)
