# Header-only: rotation angles, pose interpolation, Eigen <-> MRPT <-> array conversions.
add_library(hmcl_geometry INTERFACE)
add_library(hmcl::geometry ALIAS hmcl_geometry)
target_include_directories(hmcl_geometry INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_geometry INTERFACE Eigen3::Eigen mrpt::poses)
