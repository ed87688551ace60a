add_library(hmcl_launch
  src/launch_plan.cpp
  src/supervisor.cpp)
add_library(hmcl::launch ALIAS hmcl_launch)
target_include_directories(hmcl_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_launch PUBLIC hmcl::core yaml-cpp)
hmcl_target_warnings(hmcl_launch)
