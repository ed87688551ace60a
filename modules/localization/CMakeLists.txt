# The motion model alone, for the calibration (which fits its parameters) without the filter.
add_library(hmcl_motion_model src/motion_model.cpp)
add_library(hmcl::motion_model ALIAS hmcl_motion_model)
target_include_directories(hmcl_motion_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_motion_model PUBLIC hmcl::config mrpt::poses mrpt::random Eigen3::Eigen)
hmcl_target_warnings(hmcl_motion_model)

# The filter (no LCM): steps, particle set, observation terms and their registry, config setup.
add_library(hmcl_localization
  src/drift_learner.cpp
  src/filter_setup.cpp
  src/kld.cpp
  src/localizer.cpp
  src/input_checks.cpp
  src/measurement_sync.cpp
  src/observation_term.cpp
  src/particle_set.cpp
  src/terms/height_attitude_terms.cpp
  src/terms/range_terms.cpp)
add_library(hmcl::localization ALIAS hmcl_localization)
target_include_directories(hmcl_localization PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hmcl_localization
  PUBLIC hmcl::config hmcl::motion_model hmcl::geometry hmcl::observation hmcl::map mrpt::poses mrpt::random Eigen3::Eigen
  PRIVATE OpenMP::OpenMP_CXX)
hmcl_target_warnings(hmcl_localization)

# The LCM module around it (hmcl-localize's body): sensor handlers, sync, publishing.
add_library(hmcl_localization_node
  node/src/localize_module.cpp
  node/src/odometry_restart.cpp
  node/src/resume_state.cpp
  node/src/sensor_handlers.cpp)
add_library(hmcl::localization_node ALIAS hmcl_localization_node)
target_include_directories(hmcl_localization_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/node/include)
target_link_libraries(hmcl_localization_node PUBLIC hmcl::localization hmcl::kinematics hmcl::core hmcl::msgs)
hmcl_target_warnings(hmcl_localization_node)
