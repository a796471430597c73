afsd_add_gtest(afsd_drivers_unit_tests LABEL unit
  SOURCES codec_test.cpp in_process_bus_test.cpp
  LIBS afsd_drivers)
afsd_add_gtest(afsd_drivers_integration_tests LABEL integration
  SOURCES integration_test.cpp
  LIBS afsd_drivers)
