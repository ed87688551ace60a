add_library(hmcl_odometry src/walking_odometry.cpp)
add_library(hmcl::odometry ALIAS hmcl_odometry)
target_include_directories(hmcl_odometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_odometry PUBLIC hmcl::kinematics hmcl::config Eigen3::Eigen PRIVATE hmcl::geometry)
hmcl_target_warnings(hmcl_odometry)

# The process's module (LCM messages on a Bus), apart so the odometry core above stays LCM-free.
add_library(hmcl_odometry_module src/odometry_module.cpp)
add_library(hmcl::odometry_module ALIAS hmcl_odometry_module)
target_link_libraries(hmcl_odometry_module PUBLIC hmcl::odometry hmcl::geometry hmcl::core hmcl::msgs)
hmcl_target_warnings(hmcl_odometry_module)
