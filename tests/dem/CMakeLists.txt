afsd_add_gtest(dem_contact_test LABEL unit SOURCES contact_test.cpp LIBS afsd_dem)
afsd_add_gtest(dem_walls_test LABEL unit SOURCES walls_test.cpp LIBS afsd_dem)
afsd_add_gtest(dem_engine_test LABEL unit SOURCES engine_test.cpp LIBS afsd_dem afsd_dem_io)
afsd_add_gtest(dem_io_test LABEL unit SOURCES io_test.cpp LIBS afsd_dem afsd_dem_io tinyxml2::tinyxml2)
afsd_add_gtest(dem_case_file_test LABEL unit SOURCES case_file_test.cpp LIBS afsd_dem_io)
afsd_add_gtest(dem_feeder_case_test LABEL unit SOURCES feeder_case_test.cpp LIBS afsd_dem afsd_dem_io afsd_config)
afsd_add_gtest(dem_plateau_test LABEL unit SOURCES plateau_test.cpp LIBS afsd_dem)
# The reduced feeder case's bed is settled once (fixture) and every run test starts from it.
afsd_add_gtest(dem_feeder_bed_setup LABEL integration SOURCES feeder_bed_setup_test.cpp LIBS afsd_dem_io afsd_config
  PROPERTIES FIXTURES_SETUP dem_settled_bed TIMEOUT 900)
afsd_add_gtest(dem_feeder_run_test LABEL integration SOURCES feeder_run_test.cpp
  LIBS afsd_dem_io afsd_config nlohmann_json::nlohmann_json tinyxml2::tinyxml2
  PROPERTIES FIXTURES_REQUIRED dem_settled_bed)
add_dependencies(dem_feeder_run_test afsd-dem afsd-model afsd-plot)
# afsd-dem sweep on a real one-node Slurm (scripts/slurm-one-node.sh), the reduced case.
afsd_add_gtest(dem_sweep_slurm_test LABEL integration SOURCES sweep_slurm_test.cpp
  LIBS afsd_config PROPERTIES FIXTURES_REQUIRED dem_settled_bed TIMEOUT 1500)
add_dependencies(dem_sweep_slurm_test afsd-dem)
afsd_add_gtest(dem_run_case_cli_test LABEL integration SOURCES run_case_cli_test.cpp
  LIBS afsd_dem_io tinyxml2::tinyxml2 nlohmann_json::nlohmann_json)
add_dependencies(dem_run_case_cli_test afsd-dem)
