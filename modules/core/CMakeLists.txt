add_library(hmcl_core
  src/bus.cpp
  src/channels.cpp
  src/config.cpp
  src/diagnostics.cpp
  src/gaps.cpp
  src/lcm_log.cpp
  src/message_checks.cpp
  src/process.cpp
  src/stream_clock.cpp)
add_library(hmcl::core ALIAS hmcl_core)
target_include_directories(hmcl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_core PUBLIC hmcl::msgs PkgConfig::LCM Eigen3::Eigen yaml-cpp CLI11::CLI11)
hmcl_target_warnings(hmcl_core)
