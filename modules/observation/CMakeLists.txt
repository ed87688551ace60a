add_library(hmcl_observation
  src/beams.cpp
  src/params.cpp
  src/endpoint_model.cpp
  src/raycast_model.cpp
  src/height_model.cpp
  src/attitude_model.cpp)
add_library(hmcl::observation ALIAS hmcl_observation)
target_include_directories(hmcl_observation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_observation PUBLIC hmcl::config hmcl::map Eigen3::Eigen)
hmcl_target_warnings(hmcl_observation)
