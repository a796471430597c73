afsd_add_gtest(dem_contact_test LABEL unit SOURCES contact_test.cpp LIBS afsd_dem)
afsd_add_gtest(dem_walls_test LABEL unit SOURCES walls_test.cpp LIBS afsd_dem)
afsd_add_gtest(dem_engine_test LABEL unit SOURCES engine_test.cpp LIBS afsd_dem afsd_dem_io)
afsd_add_gtest(dem_io_test LABEL unit SOURCES io_test.cpp LIBS afsd_dem afsd_dem_io)
afsd_add_gtest(dem_case_file_test LABEL unit SOURCES case_file_test.cpp LIBS afsd_dem_io)
# Settles the reduced feeder bed once for every test that needs it (FIXTURES_REQUIRED dem_settled_bed).
afsd_add_gtest(dem_settled_bed_fixture LABEL integration SOURCES settled_bed_fixture.cpp LIBS afsd_dem_io
  PROPERTIES FIXTURES_SETUP dem_settled_bed TIMEOUT 900)
