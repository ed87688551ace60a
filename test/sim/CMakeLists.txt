hmcl_add_test(test_sim
  SOURCES test_world.cpp test_walk.cpp
  LIBS hmcl::sim hmcl::odometry)
