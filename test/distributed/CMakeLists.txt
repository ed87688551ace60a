hmcl_add_test(test_launch SOURCES test_launch.cpp LIBS hmcl::launch hmcl::core)
