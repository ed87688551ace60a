add_library(hmcl_kinematics
  src/robot_config.cpp
  src/robot_model.cpp)
add_library(hmcl::kinematics ALIAS hmcl_kinematics)
target_include_directories(hmcl_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(TARGET urdfdom::urdfdom_model)
  target_link_libraries(hmcl_kinematics PRIVATE urdfdom::urdfdom_model)
else()
  target_include_directories(hmcl_kinematics SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
  target_link_libraries(hmcl_kinematics PRIVATE ${urdfdom_LIBRARIES})
endif()
target_link_libraries(hmcl_kinematics PUBLIC hmcl::config Eigen3::Eigen)
hmcl_target_warnings(hmcl_kinematics)
