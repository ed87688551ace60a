# The motion model alone, for the calibration (which fits its parameters) without the filter.
add_library(hmcl_motion_model src/motion_model.cpp)
add_library(hmcl::motion_model ALIAS hmcl_motion_model)
target_include_directories(hmcl_motion_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_motion_model PUBLIC hmcl::config mrpt::poses mrpt::random Eigen3::Eigen)
hmcl_target_warnings(hmcl_motion_model)

add_library(hmcl_localization
  src/localizer.cpp
  src/input_checks.cpp
  src/measurement_sync.cpp
  src/particle_set.cpp)
add_library(hmcl::localization ALIAS hmcl_localization)
target_include_directories(hmcl_localization PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_localization
  PUBLIC hmcl::config hmcl::motion_model hmcl::geometry hmcl::observation mrpt::poses mrpt::bayes mrpt::random Eigen3::Eigen
  PRIVATE OpenMP::OpenMP_CXX)
hmcl_target_warnings(hmcl_localization)
