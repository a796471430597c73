afsd_add_gtest(afsd_drivers_unit_tests LABEL unit
  SOURCES codec_test.cpp in_process_bus_test.cpp can_link_test.cpp intake_test.cpp
  LIBS afsd_asda_a2)
afsd_add_gtest(afsd_drivers_integration_tests LABEL integration
  SOURCES integration_test.cpp
  LIBS afsd_sim_drives)

# Hardware-in-the-loop on real vcan: every test runs in its own User-Mode Linux boot through
# scripts/uml-run.sh (the target's emulator), against afsd-sim-drive as a separate process.
set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_SOURCE_DIR}/scripts/uml-run.sh)
afsd_add_gtest(afsd_drivers_hil_tests LABEL hil
  SOURCES hil_test.cpp
  LIBS afsd_sim_drives)
unset(CMAKE_CROSSCOMPILING_EMULATOR)
add_dependencies(afsd_drivers_hil_tests afsd-sim-drive)
