cmake_minimum_required(VERSION 3.25)
project(afsd_feeder VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Every executable lands in <build>/bin so the README's commands find them in one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(AFSD_WERROR "Treat compiler warnings as errors" OFF)
option(AFSD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AFSD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(AFSD_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(AFSD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; the fuzz preset)" OFF)
option(AFSD_HARDENING "Optimised builds with Debian's hardening flags, as dpkg-buildflags gives the package's own build" ON)

# fastddsgen runs one at a time (idl/ and tests/dds/ both generate from idl/): two at once once
# left a ROS 2 common.h without its enumerations.
set_property(GLOBAL APPEND PROPERTY JOB_POOLS fastddsgen=1)

add_compile_options(-Wall -Wextra -Wpedantic)
if(AFSD_WERROR)
  add_compile_options(-Werror)
endif()
# The same protections in CI's release tree as in a package built by dpkg-buildpackage, since CI
# packages that tree (scripts/build-deb.sh --from-build). _FORTIFY_SOURCE needs optimisation, and
# the sanitizers check more than it does.
if(AFSD_HARDENING AND NOT AFSD_SANITIZE AND NOT AFSD_FUZZ)
  set(optimised "$<CONFIG:Release,RelWithDebInfo,MinSizeRel>")
  add_compile_options("$<${optimised}:-fstack-protector-strong;-D_FORTIFY_SOURCE=2>")
  add_link_options("$<${optimised}:LINKER:-z,relro;LINKER:-z,now>")
endif()
if(AFSD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AFSD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AFSD_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
  endif()
  # Everything is instrumented for coverage and the sanitizers; only the fuzz targets link
  # libFuzzer's main (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # The DEM engine's GCC vectorisation hints (#pragma GCC ivdep) mean nothing to clang, and its
  # target_clones are left out under ASan, which GCC announces with __SANITIZE_ADDRESS__ and clang 14
  # does not: say it the GCC way.
  add_compile_options(-Wno-unknown-pragmas)
  add_compile_definitions(__SANITIZE_ADDRESS__=1)
endif()

# All dependencies come from Debian 12 packages (scripts/install-deps.sh installs them).
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(prometheus-cpp REQUIRED CONFIG)
find_program(FASTDDSGEN fastddsgen REQUIRED)
if(AFSD_BUILD_TESTS)
  find_package(GTest REQUIRED)
  # The tests read the ParaView files back with it (tests/dem/io_test.cpp).
  find_package(tinyxml2 REQUIRED)
endif()
if(AFSD_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# The shipped configuration: programs run from the build tree (build/bin) default to the source tree's
# config/, installed ones to AFSD_INSTALLED_CONFIG_DIR (/etc/afsd-feeder for the package; docs/install.md).
include(GNUInstallDirs)
set(AFSD_CONFIG_DIR "${CMAKE_SOURCE_DIR}/config" CACHE PATH "Directory holding afsd-feeder.yaml and powders/")
# Empty: it follows the prefix, also when a tree is configured again under another one.
set(AFSD_INSTALLED_CONFIG_DIR "" CACHE PATH
    "Where the installed programs look for afsd-feeder.yaml (empty: <sysconfdir>/afsd-feeder)")
if(AFSD_INSTALLED_CONFIG_DIR STREQUAL "")
  set(AFSD_INSTALLED_CONFIG_DIR "${CMAKE_INSTALL_FULL_SYSCONFDIR}/afsd-feeder")
endif()

add_subdirectory(models)
add_subdirectory(config)
add_subdirectory(drivers)
add_subdirectory(idl)
add_subdirectory(dds)
add_subdirectory(daemon)
add_subdirectory(tools)

include(cmake/AfsdInstall.cmake)

if(AFSD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AFSD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(AFSD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
