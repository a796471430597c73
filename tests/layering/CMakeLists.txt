# The include rules between the layers (models/, the CANopen layer of drivers/), read from the
# source tree.
afsd_add_gtest(test_layering LABEL unit SOURCES test_includes.cpp)
# No file of the tree cites documents outside the repository.
afsd_add_gtest(test_citations LABEL unit SOURCES test_citations.cpp)
