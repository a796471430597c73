afsd_add_gtest(test_feeder_model LABEL unit
  SOURCES test_feeder_model.cpp test_mfr_fit.cpp test_rf_fit.cpp test_calibration.cpp
  LIBS afsd_models afsd_config)  # afsd_config: the shipped powders (tests/support/powders.hpp)
