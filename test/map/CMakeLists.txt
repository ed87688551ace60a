hmcl_add_test(test_map SOURCES test_map.cpp LIBS hmcl::map hmcl::sim ${PCL_LIBRARIES})
target_include_directories(test_map SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
