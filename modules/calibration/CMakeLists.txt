add_library(hmcl_calibration
  src/drift_calibration.cpp
  src/evaluation.cpp
  src/increments.cpp
  src/report.cpp)
add_library(hmcl::calibration ALIAS hmcl_calibration)
target_include_directories(hmcl_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_calibration
  PUBLIC hmcl::config hmcl::motion_model hmcl::geometry mrpt::poses Eigen3::Eigen
  PRIVATE Ceres::ceres yaml-cpp)
hmcl_target_warnings(hmcl_calibration)
