afsd_add_gtest(test_afsd_model_cli LABEL integration
  SOURCES test_afsd_model_cli.cpp
  LIBS afsd_models afsd_config nlohmann_json::nlohmann_json)
add_dependencies(test_afsd_model_cli afsd-model)
afsd_add_gtest(test_afsd_plot_cli LABEL integration
  SOURCES test_afsd_plot_cli.cpp
  LIBS PkgConfig::CAIRO)
add_dependencies(test_afsd_plot_cli afsd-plot)
# No project library to bring the source root in: tests/support/ needs it.
target_include_directories(test_afsd_plot_cli PRIVATE ${CMAKE_SOURCE_DIR})
afsd_add_gtest(test_afsd_model_figures LABEL integration
  SOURCES test_afsd_model_figures.cpp
  LIBS afsd_config PkgConfig::CAIRO nlohmann_json::nlohmann_json)
add_dependencies(test_afsd_model_figures afsd-model)
afsd_add_gtest(test_sdo_args LABEL unit
  SOURCES test_sdo_args.cpp
  LIBS afsd_sdo_args)
