add_executable(hmcl-odometry main.cpp)
target_link_libraries(hmcl-odometry PRIVATE hmcl::odometry hmcl::geometry hmcl::core hmcl::msgs)
hmcl_target_warnings(hmcl-odometry)
