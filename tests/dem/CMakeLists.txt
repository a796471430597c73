afsd_add_gtest(dem_contact_test LABEL unit SOURCES contact_test.cpp LIBS afsd_dem)
afsd_add_gtest(dem_walls_test LABEL unit SOURCES walls_test.cpp LIBS afsd_dem)
afsd_add_gtest(dem_engine_test LABEL unit SOURCES engine_test.cpp LIBS afsd_dem afsd_dem_io)
afsd_add_gtest(dem_io_test LABEL unit SOURCES io_test.cpp LIBS afsd_dem afsd_dem_io)
