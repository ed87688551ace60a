hmcl_add_test(test_sim
  SOURCES test_world.cpp
  LIBS hmcl::sim)
