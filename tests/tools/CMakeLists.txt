afsd_add_gtest(test_afsd_model_cli LABEL integration
  SOURCES test_afsd_model_cli.cpp
  LIBS afsd_models nlohmann_json::nlohmann_json)
add_dependencies(test_afsd_model_cli afsd-model)
