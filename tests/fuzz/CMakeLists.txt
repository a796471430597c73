# libFuzzer targets (docs/fuzzing.md): configured only with AFSD_FUZZ (the fuzz preset: clang, every
# library instrumented with -fsanitize=fuzzer-no-link,address,undefined). `cmake --build --preset
# fuzz` builds fuzz_targets, i.e. these and the libraries they need. Seeds: corpus/<target>/.

# afsd_add_fuzzer(NAME LIBS ...): tests/fuzz/NAME.cpp linked with libFuzzer's main.
function(afsd_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE AFSD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(fuzz_targets ${name})
endfunction()

add_custom_target(fuzz_targets)

afsd_add_fuzzer(fuzz_can_decoders LIBS afsd_canopen afsd_asda_a2)
afsd_add_fuzzer(fuzz_canopen_master LIBS afsd_canopen afsd_asda_a2)
afsd_add_fuzzer(fuzz_sim_drive LIBS afsd_sim_drives)
afsd_add_fuzzer(fuzz_feeder_config LIBS afsd_config afsd_daemon)
afsd_add_fuzzer(fuzz_powder LIBS afsd_config)
afsd_add_fuzzer(fuzz_command LIBS afsd_daemon afsd_dds)
afsd_add_fuzzer(fuzz_csv LIBS afsd_config)
afsd_add_fuzzer(fuzz_dem_case LIBS afsd_dem_io)
afsd_add_fuzzer(fuzz_dem_stl LIBS afsd_dem_io)
afsd_add_fuzzer(fuzz_dem_checkpoint LIBS afsd_dem_io)
afsd_add_fuzzer(fuzz_candump_log LIBS afsd_replay)
