include(GoogleTest)

# The settled bed of the reduced feeder DEM case (tests/support/dem_config.hpp), shared by the DEM
# tests; the dem_settled_bed fixture fills it once.
set(AFSD_DEM_TEST_CACHE_DIR ${CMAKE_BINARY_DIR}/test-dem-cache)

# afsd_add_gtest(NAME LABEL unit|integration|hil [PREFIX P] SOURCES ... LIBS ... [PROPERTIES K V ...])
# One GoogleTest executable whose tests CTest discovers and labels; PREFIX goes before each CTest
# name (for a second build of the same test source); PROPERTIES are further CTest properties of every
# test in it (FIXTURES_SETUP / FIXTURES_REQUIRED).
function(afsd_add_gtest name)
  cmake_parse_arguments(T "" "LABEL;PREFIX" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  if(NOT T_LABEL MATCHES "^(unit|integration|hil)$")
    message(FATAL_ERROR "afsd_add_gtest(${name}): LABEL must be unit, integration or hil")
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    AFSD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    AFSD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_definitions(${name} PRIVATE AFSD_DEM_TEST_CACHE_DIR="${AFSD_DEM_TEST_CACHE_DIR}")
  gtest_discover_tests(${name} TEST_PREFIX "${T_PREFIX}" PROPERTIES LABELS ${T_LABEL} ${T_PROPERTIES}
                       DISCOVERY_TIMEOUT 60)
  add_dependencies(${T_LABEL}_tests ${name})
endfunction()

# One target per label, so a build can make just what `ctest -L LABEL` runs (CI's sanitizer pass
# builds unit_tests only).
add_custom_target(unit_tests)
add_custom_target(integration_tests)
add_custom_target(hil_tests)

add_subdirectory(models)
add_subdirectory(config)
add_subdirectory(tools)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(dem)
add_subdirectory(dds)
add_subdirectory(layering)
add_subdirectory(recorder)
add_subdirectory(system)
