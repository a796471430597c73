add_subdirectory(dds)
add_subdirectory(control)
add_subdirectory(rt)
