add_executable(hmcl-calibrate main.cpp log_input.cpp)
target_link_libraries(hmcl-calibrate PRIVATE hmcl::calibration hmcl::geometry hmcl::odometry hmcl::core hmcl::msgs Ceres::ceres CLI11::CLI11)
hmcl_target_warnings(hmcl-calibrate)
