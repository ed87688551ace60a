add_library(hmcl_map
  src/occupancy_map.cpp
  src/occupancy_grid.cpp
  src/distance_field.cpp)
add_library(hmcl::map ALIAS hmcl_map)
target_include_directories(hmcl_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(hmcl_map SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hmcl_map PUBLIC hmcl::config Eigen3::Eigen ${OCTOMAP_LIBRARIES} PRIVATE ${PCL_LIBRARIES} Threads::Threads OpenMP::OpenMP_CXX)
hmcl_target_warnings(hmcl_map)
