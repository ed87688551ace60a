if(NOT TARGET hmcl_observation)
  message(STATUS "hmcl: modules/observation not present yet; skipping modules/localization")
  return()
endif()
add_library(hmcl_localization
  src/localizer.cpp
  src/input_checks.cpp
  src/measurement_sync.cpp
  src/motion_model.cpp
  src/particle_set.cpp)
add_library(hmcl::localization ALIAS hmcl_localization)
target_include_directories(hmcl_localization PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_localization
  PUBLIC hmcl::core hmcl::observation mrpt::poses mrpt::bayes mrpt::random Eigen3::Eigen
  PRIVATE OpenMP::OpenMP_CXX)
hmcl_target_warnings(hmcl_localization)
