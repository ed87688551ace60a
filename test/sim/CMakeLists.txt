hmcl_add_test(test_sim
  SOURCES test_world.cpp test_walk.cpp test_cli.cpp test_g1.cpp test_mismatch.cpp
  LIBS hmcl::sim_log hmcl::odometry hmcl::geometry yaml-cpp)
add_dependencies(test_sim hmcl-sim)  # test_cli runs the app
hmcl_add_benchmark(bench_sim
  SOURCES bench_sim.cpp
  LIBS hmcl::sim)

# The G1's lidar and depth camera fused in one filter vs each alone (issue 18), through the apps.
if(TARGET hmcl-odometry AND TARGET hmcl-localize AND TARGET hmcl-eval)
  add_test(NAME G1Fusion.LidarAndDepthInOneFilterScoreBothClouds
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/g1_fusion.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(G1Fusion.LidarAndDepthInOneFilterScoreBothClouds PROPERTIES
    TIMEOUT 600 PASS_REGULAR_EXPRESSION "g1 fusion OK" SKIP_REGULAR_EXPRESSION "g1 fusion skipped")
endif()
