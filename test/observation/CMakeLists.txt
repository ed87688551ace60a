hmcl_add_test(test_observation SOURCES test_observation.cpp LIBS hmcl::observation)
