# afsd-web (docs/web.md). The page's files in assets/ are compiled into the program by
# cmake/EmbedFiles.cmake at build time, so the build tree and the package serve the same page.
set(AFSD_WEB_ASSETS ${CMAKE_CURRENT_SOURCE_DIR}/assets/index.html ${CMAKE_CURRENT_SOURCE_DIR}/assets/app.js
                    ${CMAKE_CURRENT_SOURCE_DIR}/assets/style.css)
set(AFSD_WEB_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
# A list cannot pass through a command line: "|" between the files instead of ";".
string(REPLACE ";" "|" AFSD_WEB_ASSETS_ARG "${AFSD_WEB_ASSETS}")
add_custom_command(
  OUTPUT ${AFSD_WEB_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${AFSD_WEB_ASSETS_CPP} -DNAMESPACE=afsd::web
          -DHEADER=tools/web/web_assets.hpp -DINPUTS=${AFSD_WEB_ASSETS_ARG} -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${AFSD_WEB_ASSETS} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding afsd-web's page"
  VERBATIM)

# afsd_web: everything but main(), for the unit tests of its guards and metrics.
add_library(afsd_web web_options.cpp rig_state.cpp metrics.cpp live_map.cpp web_server.cpp ${AFSD_WEB_ASSETS_CPP})
target_link_libraries(afsd_web PUBLIC afsd_dds_tools afsd_feeder_figures afsd_config prometheus-cpp::core
                                      PkgConfig::HTTPLIB)
add_executable(afsd-web afsd_web.cpp)
target_link_libraries(afsd-web PRIVATE afsd_web CLI11::CLI11)
