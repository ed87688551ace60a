# hmcl::sim: worlds, walking, sensors, map export (no LCM). hmcl::sim_log: writing a run as an
# LCM log with its manifest (the LCM side, for hmcl-sim and tests).
add_library(hmcl_sim
  src/world.cpp
  src/footsteps.cpp
  src/leg_ik.cpp
  src/walker.cpp
  src/sensors.cpp
  src/lidar3d.cpp
  src/simulation.cpp
  src/map_export.cpp)
add_library(hmcl::sim ALIAS hmcl_sim)
target_include_directories(hmcl_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hmcl_sim SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_link_libraries(hmcl_sim PUBLIC hmcl::config hmcl::kinematics Eigen3::Eigen ${OCTOMAP_LIBRARIES} ${PCL_LIBRARIES}
                               PRIVATE hmcl::geometry yaml-cpp)
hmcl_target_warnings(hmcl_sim)

add_library(hmcl_sim_log src/sim_log.cpp)
add_library(hmcl::sim_log ALIAS hmcl_sim_log)
target_link_libraries(hmcl_sim_log PUBLIC hmcl::sim hmcl::core hmcl::msgs PRIVATE yaml-cpp)
hmcl_target_warnings(hmcl_sim_log)
