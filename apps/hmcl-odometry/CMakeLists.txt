add_executable(hmcl-odometry main.cpp)
target_link_libraries(hmcl-odometry PRIVATE hmcl::odometry_module)
hmcl_target_warnings(hmcl-odometry)
