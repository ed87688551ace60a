add_executable(hmcl-calibrate main.cpp log_input.cpp)
target_link_libraries(hmcl-calibrate PRIVATE hmcl::calibration hmcl::geometry hmcl::odometry hmcl::core hmcl::msgs Ceres::ceres CLI11::CLI11)
# Logs without ODOMETRY are run through the walking odometry of hmcl's Nao unless told otherwise.
target_compile_definitions(hmcl-calibrate PRIVATE
  HMCL_DEFAULT_ODOMETRY_CONFIG="${HMCL_SOURCE_DIR}/config/robots/nao/odometry.yaml")
hmcl_target_warnings(hmcl-calibrate)
