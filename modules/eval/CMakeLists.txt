add_library(hmcl_eval
  src/trajectory.cpp
  src/evaluation.cpp
  src/odometry_drift.cpp
  src/report.cpp
  src/plots.cpp)
add_library(hmcl::eval ALIAS hmcl_eval)
target_include_directories(hmcl_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_eval PUBLIC Eigen3::Eigen PRIVATE hmcl::geometry yaml-cpp)
hmcl_target_warnings(hmcl_eval)

# Reading result logs (LCM), apart so the evaluation core above stays LCM-free.
add_library(hmcl_eval_log src/result_log.cpp)
add_library(hmcl::eval_log ALIAS hmcl_eval_log)
target_link_libraries(hmcl_eval_log PUBLIC hmcl::eval hmcl::core hmcl::msgs)
hmcl_target_warnings(hmcl_eval_log)
