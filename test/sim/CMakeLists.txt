hmcl_add_test(test_sim
  SOURCES test_world.cpp test_walk.cpp
  LIBS hmcl::sim hmcl::odometry)
hmcl_add_benchmark(bench_sim
  SOURCES bench_sim.cpp
  LIBS hmcl::sim)
