enable_language(C)
find_package(CycloneDDS REQUIRED)
set(afsd_idl_dir ${CMAKE_SOURCE_DIR}/idl)
idlc_generate(TARGET afsd_cyclone_idl
  FILES ${afsd_idl_dir}/common.idl ${afsd_idl_dir}/command.idl ${afsd_idl_dir}/drive.idl ${afsd_idl_dir}/feeder.idl
  INCLUDES ${afsd_idl_dir})
add_executable(afsd-cyclone-client afsd_cyclone_client.c)
set_target_properties(afsd-cyclone-client PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
# getpid() under -std=c11
target_compile_definitions(afsd-cyclone-client PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(afsd-cyclone-client PRIVATE afsd_cyclone_idl CycloneDDS::ddsc)
