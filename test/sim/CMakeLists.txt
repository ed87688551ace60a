hmcl_add_test(test_sim
  SOURCES test_world.cpp test_walk.cpp test_cli.cpp test_g1.cpp test_mismatch.cpp
  LIBS hmcl::sim_log hmcl::odometry hmcl::geometry yaml-cpp)
add_dependencies(test_sim hmcl-sim)  # test_cli runs the app
hmcl_add_benchmark(bench_sim
  SOURCES bench_sim.cpp
  LIBS hmcl::sim)
