add_subdirectory(dds)
add_subdirectory(control)
add_subdirectory(rt)
add_subdirectory(systemd)
