add_library(hmcl_sim
  src/world.cpp
  src/footsteps.cpp
  src/leg_ik.cpp
  src/walker.cpp
  src/sensors.cpp
  src/lidar3d.cpp
  src/simulation.cpp
  src/sim_log.cpp
  src/map_export.cpp)
add_library(hmcl::sim ALIAS hmcl_sim)
target_include_directories(hmcl_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hmcl_sim SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_link_libraries(hmcl_sim PUBLIC hmcl::core hmcl::msgs hmcl::kinematics Eigen3::Eigen yaml-cpp ${OCTOMAP_LIBRARIES} ${PCL_LIBRARIES})
hmcl_target_warnings(hmcl_sim)
