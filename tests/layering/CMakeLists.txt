# The include rules between the layers (models/, the CANopen layer of drivers/), read from the
# source tree.
afsd_add_gtest(test_layering LABEL unit SOURCES test_includes.cpp)
# No file of the tree cites documents outside the repository.
afsd_add_gtest(test_citations LABEL unit SOURCES test_citations.cpp)
# GCC 12's <regex> warns maybe-uninitialized inside libstdc++ (std::function in _NFA) under the
# sanitizer build's optimisation: a false positive in the library, not in this test.
target_compile_options(test_layering PRIVATE -Wno-maybe-uninitialized)
