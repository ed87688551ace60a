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
  # G1 global localization in geb079 with the particle count by floor area.
  add_test(NAME G1Global.Geb079ConvergesWithinOneMetreOnThreeWalks
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/g1_global_geb079.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(G1Global.Geb079ConvergesWithinOneMetreOnThreeWalks PROPERTIES
    TIMEOUT 300 PASS_REGULAR_EXPRESSION "g1 global OK" SKIP_REGULAR_EXPRESSION "g1 global skipped")
endif()
