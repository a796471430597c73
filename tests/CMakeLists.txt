include(GoogleTest)

# afsd_add_gtest(NAME LABEL unit|integration|hil SOURCES ... LIBS ...)
# One GoogleTest executable whose tests CTest discovers and labels.
function(afsd_add_gtest name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LABEL MATCHES "^(unit|integration|hil)$")
    message(FATAL_ERROR "afsd_add_gtest(${name}): LABEL must be unit, integration or hil")
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    AFSD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    AFSD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(models)
add_subdirectory(config)
add_subdirectory(tools)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(dem)
add_subdirectory(dds)
