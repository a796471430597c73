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
afsd_add_gtest(test_web_guards LABEL unit
  SOURCES test_web_guards.cpp
  LIBS afsd_web)
# <regex> (tests/support/prometheus_text.hpp) under the sanitizer build: GCC 12's maybe-uninitialized
# false positive inside libstdc++, as for test_layering.
target_compile_options(test_web_guards PRIVATE -Wno-maybe-uninitialized)
# afsd-web against the daemon; DashboardInABrowser runs tests/tools/web_dashboard.py in headless
# Chromium (chromium, chromium-driver, python3-selenium) and keeps its screenshots in
# test-artefacts/afsd-web/ of the build directory.
afsd_add_gtest(test_afsd_web LABEL integration
  SOURCES test_afsd_web.cpp
  LIBS afsd_config PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(test_afsd_web PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(test_afsd_web PRIVATE AFSD_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(test_afsd_web afsd-web afsd-feederd afsd-cmd)
afsd_add_gtest(test_sdo_args LABEL unit
  SOURCES test_sdo_args.cpp
  LIBS afsd_sdo_args)
